//! Builds the paper's scene, prints its counts, settles it and runs a fixed wave.
//!
//! `cargo run --release -p peristalsis-coupling --example paper_scene [SECONDS] [WAVE_SPEED]`

use peristalsis_coupling::scenes::{tube, Liquid, SceneParameters};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().map(|a| a.parse()).transpose()?.unwrap_or(1.0);
    let wave: f64 = args.next().map(|a| a.parse()).transpose()?.unwrap_or(0.05);
    let mut params = SceneParameters::default();
    params.world.guard.max_leak_fraction = 1.0;
    params.world.guard.max_density_error = 100.0;
    if let Ok(c0) = std::env::var("SOUND_SPEED") {
        params.sound_speed = c0.parse()?;
    }
    if let Ok(skin) = std::env::var("SKIN") {
        params.neighbour_skin = skin.parse()?;
    }
    let mut world = tube(&params, Liquid::Bath)?;
    println!("membrane {} particles, liquid {} particles ({} luminal)", world.membrane.len(), world.fluid.len(), world.luminal_count());
    let limits = world.stability_limits();
    println!("limits: {limits:?}, binding {:?}", limits.binding());
    let t0 = std::time::Instant::now();
    world.settle(0.5)?;
    println!("settled radius {:.5} m after 0.5 s ({:.1} s wall)", world.settled_radius(), t0.elapsed().as_secs_f64());
    world.actuator.wave_speed = wave;
    let steps = (seconds / world.params.time_step).round() as usize;
    for s in 0..steps {
        let st = world.step()?;
        if s % 50 == 0 || s + 1 == steps {
            println!(
                "t={:.2} x_c={:.3} v_com={:.4e} wall={:.3e} eps={:.4} eps_s={:.4} T={:.2e}/{:.2e} drho={:.3}/{:.3} leaks={} closed={} ke={:.2e}",
                st.time, st.wave_position, st.luminal_velocity, st.wall_velocity, st.strain, st.strain_settled, st.tension_mean, st.tension_max,
                st.density_error_max, st.density_error_mean, st.leaks, st.closed_rings, st.kinetic_energy
            );
        }
    }
    println!("{:.2} s wall, {} neighbour rebuilds", t0.elapsed().as_secs_f64(), world.sph.neighbour_rebuilds());
    Ok(())
}

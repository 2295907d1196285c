//! `speed_accuracy.md`, the study's summary in words and tables.

use super::compare::{fidelity_rows, find};
use super::{
    analytic_orders, choose_fast, choose_per_viscosity, compare, compare_at, model_view, time_order, FidelityResult, Group,
    SpeedAccuracyConfig, SpeedAccuracyResults,
};
use peristalsis_core::table::Table;
use peristalsis_scenarios::scenario::SceneKind;
use std::fmt::Write as _;

fn fmt_pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1}%", 100.0 * x)
    } else {
        "–".into()
    }
}

fn fmt_pp(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1} pp", 100.0 * x)
    } else {
        "–".into()
    }
}

fn fmt_cm(x: f64) -> String {
    if x.is_finite() {
        format!("{:.0}", 100.0 * x)
    } else {
        "–".into()
    }
}
/// `speed_accuracy.md`: the fidelity table, v* per fidelity, bath vs lumen, the viscosity
/// models, the analytic cases and the choice.
pub fn summary_markdown(config: &SpeedAccuracyConfig, results: &SpeedAccuracyResults, wall_seconds: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Speed and accuracy\n");
    for (sealed, title) in [(false, "The paper's wall"), (true, "The sealed wall")] {
        if let Some((config, results)) = model_view(config, results, sealed) {
            let _ = writeln!(s, "## {title}\n");
            overview(&mut s, &config, &results, wall_seconds);
            per_viscosity(&mut s, &config, &results);
            plateau_table(&mut s, &config, &results);
        }
    }
    comparisons(&mut s, results);
    analytic(&mut s, results);
    s
}

/// The method, the fidelity table and the fast-fidelity choice.
fn overview(s: &mut String, config: &SpeedAccuracyConfig, results: &SpeedAccuracyResults, wall_seconds: f64) {
    let choice = choose_fast(config, results);
    let _ = writeln!(
        s,
        "Fixed waves at {:?} cm/s × μ = {:?} Pa·s (LAMMPS-compatible unless noted), {} s after {} s settling; plateau = the \
         second half. Errors, over the points both runs completed (a run the guard stopped is excluded): relative error of \
         plateau v_COM (per viscosity mean|Δ|/mean|ref| over the speeds, then averaged), mean |Δε| in percentage points (ε \
         changes sign, so absolute), and the largest |Δv*|, against the paper fidelity `{}` and the finest run `{}`. Cost per run: particles \
         and planned particle-steps (particles × duration/dt); wall = all points, settling included. {:.0} s wall in all.\n",
        config.speeds.iter().map(|v| (v * 1e4).round() / 100.0).collect::<Vec<_>>(),
        config.viscosities,
        config.duration,
        config.settle,
        config.paper,
        config.finest,
        wall_seconds
    );
    let _ = writeln!(
        s,
        "| fidelity | group | particles | dt [s] | points ran | particle-steps / run (planned) | wall [s] | v_COM err vs paper | \\|Δε\\| vs paper [pp] | \\|Δv*\\| vs paper [cm/s] | v_COM err vs finest | \\|Δε\\| vs finest [pp] | \\|Δv*\\| vs finest [cm/s] | within tol. |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (r, cp, cf, ok) in fidelity_rows(config, results) {
        let _ = writeln!(
            s,
            "| `{}` | {} | {} | {:.1e} | {}/{} | {:.2e} | {:.0} | {} | {} | {} | {} | {} | {} | {} |",
            r.fidelity.label,
            r.fidelity.group.name(),
            r.particles(),
            r.time_step(),
            r.completed(),
            r.points.len(),
            r.planned_particle_steps(config.duration),
            r.wall_seconds(),
            fmt_pct(cp.v_com),
            fmt_pp(cp.strain),
            fmt_cm(cp.v_star),
            fmt_pct(cf.v_com),
            fmt_pp(cf.strain),
            fmt_cm(cf.v_star),
            if r.fidelity.group != Group::Ladder {
                "–"
            } else if ok {
                "yes"
            } else {
                "no"
            }
        );
        if let Some(e) = &r.error {
            let _ = writeln!(s, "\n`{}` failed: {e}\n", r.fidelity.label);
        }
    }
    let _ = writeln!(
        s,
        "\n**Fast fidelity.** Tolerance: mean v_COM error ≤ {:.0}% of the paper fidelity and |Δv*| ≤ {:.0} cm/s (one speed step) at \
         every viscosity, every point run. Choice: **{}**. {}.\n",
        100.0 * config.tolerance_v_com,
        100.0 * config.tolerance_v_star,
        choice.fidelity.as_deref().unwrap_or("none"),
        choice.reason
    );
}

/// Per viscosity against the paper fidelity, and the cheapest rung within tolerance at each.
fn per_viscosity(s: &mut String, config: &SpeedAccuracyConfig, results: &SpeedAccuracyResults) {
    if let Some(paper) = find(results, &config.paper) {
        let _ = writeln!(s, "### Per viscosity, against `{}`\n", paper.fidelity.label);
        let _ = write!(s, "| fidelity |");
        for mu in &config.viscosities {
            let _ = write!(s, " μ = {mu:.2e}: v_COM err, \\|Δε\\|, \\|Δv*\\| [cm/s], ran |");
        }
        let _ = writeln!(s);
        let _ = writeln!(s, "|---|{}", "---|".repeat(config.viscosities.len()));
        for r in &results.fidelities {
            let _ = write!(s, "| `{}` |", r.fidelity.label);
            for &mu in &config.viscosities {
                let at: Vec<_> = r.points.iter().filter(|p| p.point.viscosity == mu).collect();
                if at.is_empty() {
                    let _ = write!(s, " – |");
                    continue;
                }
                let c = compare_at(r, paper, Some(mu));
                let ran = at.iter().filter(|p| p.point.completed).count();
                let _ = write!(s, " {}, {}, {}, {}/{} |", fmt_pct(c.v_com), fmt_pp(c.strain), fmt_cm(c.v_star), ran, at.len());
            }
            let _ = writeln!(s);
        }
        let per = choose_per_viscosity(config, results);
        let _ = writeln!(
            s,
            "\nCheapest fidelity within tolerance per viscosity (same tolerance, on that viscosity's points): {}.\n",
            per.iter()
                .map(|(mu, f)| format!("μ = {mu:.2e}: {}", f.as_deref().map_or("none".to_string(), |f| format!("`{f}`"))))
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
}

/// v* and the plateau values of every rung and point.
fn plateau_table(s: &mut String, config: &SpeedAccuracyConfig, results: &SpeedAccuracyResults) {
    let _ = writeln!(s, "### v* and plateau values [cm/s, %]\n");
    let mut header = vec!["fidelity".to_string()];
    header.extend(config.viscosities.iter().map(|mu| format!("v* μ={mu:.2e}")));
    for mu in &config.viscosities {
        header.extend(config.speeds.iter().map(|v| format!("v_COM, ε at μ={mu:.1e}, {:.0} cm/s", 100.0 * v)));
    }
    let mut table = Table::new(header);
    for r in &results.fidelities {
        let mut row = vec![format!("`{}`", r.fidelity.label)];
        for mu in &config.viscosities {
            row.push(fmt_cm(r.v_star.iter().find(|(m, _)| m == mu).map_or(f64::NAN, |x| x.1)));
        }
        for mu in &config.viscosities {
            for v in &config.speeds {
                row.push(match r.points.iter().find(|p| p.point.viscosity == *mu && p.point.wave_speed == *v) {
                    Some(p) => format!(
                        "{:.2}, {:.1}{}",
                        100.0 * p.point.v_com,
                        100.0 * p.point.strain,
                        if p.point.completed { "" } else { " (stopped)" }
                    ),
                    None => "–".to_string(),
                });
            }
        }
        table.push(row);
    }
    s.push_str(&table.to_markdown());
}

/// The ladder rung with the same scene and resolution as `r` (its default time step and
/// viscosity model).
fn ladder_twin<'a>(results: &'a SpeedAccuracyResults, r: &FidelityResult) -> Option<&'a FidelityResult> {
    results.fidelities.iter().find(|l| {
        l.fidelity.group == Group::Ladder
            && l.fidelity.sealed == r.fidelity.sealed
            && l.fidelity.kind == r.fidelity.kind
            && l.fidelity.particles_per_ring == r.fidelity.particles_per_ring
    })
}

/// Bath against lumen, the viscosity models, the time steps and the order in time.
fn comparisons(s: &mut String, results: &SpeedAccuracyResults) {
    for wall in ["", "-sealed"] {
        let (Some(bath), Some(lumen)) = (find(results, &format!("paper-3d{wall}")), find(results, &format!("lumen-3d{wall}"))) else {
            continue;
        };
        let c = compare(lumen, bath);
        let _ = writeln!(
            s,
            "\n**Bath vs lumen only** (`{}` against `{}`, same resolution and dt): v_COM differs by {} on average, ε by {}, \
             max |Δv*| = {} cm/s; the lumen-only tube costs {:.1}x fewer particle-steps.",
            lumen.fidelity.label,
            bath.fidelity.label,
            fmt_pct(c.v_com),
            fmt_pp(c.strain),
            fmt_cm(c.v_star),
            bath.particle_steps() / lumen.particle_steps()
        );
    }
    for phys in results.fidelities.iter().filter(|r| r.fidelity.group == Group::Model) {
        if let Some(lammps) = ladder_twin(results, phys) {
            let c = compare(phys, lammps);
            let _ = writeln!(
                s,
                "\n**Viscosity models** (`{}` against `{}`): {}/{} points ran; v_COM differs by {}, ε by {}; v* per viscosity \
                 physical {:?} vs LAMMPS-compatible {:?} cm/s; dt {:.2e} vs {:.2e} s; wall {:.0} vs {:.0} s.",
                phys.fidelity.label,
                lammps.fidelity.label,
                phys.completed(),
                phys.points.len(),
                fmt_pct(c.v_com),
                fmt_pp(c.strain),
                phys.v_star.iter().map(|x| (100.0 * x.1).round()).collect::<Vec<_>>(),
                lammps.v_star.iter().map(|x| (100.0 * x.1).round()).collect::<Vec<_>>(),
                phys.time_step(),
                lammps.time_step(),
                phys.wall_seconds(),
                lammps.wall_seconds()
            );
        }
    }
    for ts in results.fidelities.iter().filter(|r| r.fidelity.group == Group::TimeStep) {
        if let Some(base) = ladder_twin(results, ts) {
            let c = compare(base, ts);
            let _ = writeln!(
                s,
                "\n**Time step** `{}` (dt {:.1e} s) against `{}` (dt {:.1e} s), {} common points: v_COM differs by {}, ε by {}, max |Δv*| {} cm/s; \
                 {}/{} points ran at the smaller dt, {}/{} at the larger.",
                ts.fidelity.label,
                ts.time_step(),
                base.fidelity.label,
                base.time_step(),
                c.points,
                fmt_pct(c.v_com),
                fmt_pp(c.strain),
                fmt_cm(c.v_star),
                ts.completed(),
                ts.points.len(),
                base.completed(),
                base.points.len()
            );
        }
    }
    for kind in [SceneKind::Coarse3d, SceneKind::Paper3d] {
        if let Some((pairs, order)) = time_order(results, kind) {
            let _ = writeln!(
                s,
                "\n**Time step, {}**: v_COM error against the smallest dt: {}; observed order in time {:.2}.",
                kind.name(),
                pairs.iter().map(|(dt, e)| format!("dt {dt:.1e} s: {}", fmt_pct(*e))).collect::<Vec<_>>().join(", "),
                order
            );
        }
    }
}

/// The analytic cases: error, cost and observed order.
fn analytic(s: &mut String, results: &SpeedAccuracyResults) {
    let _ = writeln!(s, "\n## Analytic cases ({:.0} s wall)\n", results.analytic_wall_seconds);
    let mut table = Table::new(["case", "resolution", "error", "particles", "steps", "particle-steps", "wall [s]"]);
    for a in &results.analytic {
        table.push([
            a.case.clone(),
            a.resolution.to_string(),
            format!("{:.3e}", a.error),
            a.particles.to_string(),
            a.steps.to_string(),
            format!("{:.2e}", a.particles as f64 * a.steps as f64),
            format!("{:.2}", a.wall_seconds),
        ]);
    }
    s.push_str(&table.to_markdown());
    for (case, order) in analytic_orders(&results.analytic) {
        let _ = writeln!(s, "\nObserved order in space, {case}: {order:.2} (log-log slope of error against spacing).");
    }
    let _ = writeln!(
        s,
        "\nOrder in time of the analytic cases: not measured — `run_plate_flow` and `pumping::validate` choose their own time step \
         (0.9 × the binding limit); the time-step series above (reproduction runs) stands in for it."
    );
}

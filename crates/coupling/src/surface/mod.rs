//! A wall that holds: the membrane as a closed surface, a wall force that
//! diverges at the surface, and a swept check that no liquid particle crossed it.
//!
//! The paper's contact ([`crate::CosineContact`]) acts between particle centres with a
//! bounded force and a cut-off below the lattice pitch, so liquid tunnels through the mesh
//! (docs/model.md §1.4). This module treats the wall as its surface instead:
//!
//! * [`WallSurface`]: the lattice as triangles (3D tube: two per lattice cell, periodic along
//!   the axis, normals outward) or segments (2D ring and channel walls), each element a
//!   `[usize; D]` of membrane particle indices (D corners: a triangle in 3D, a segment in 2D).
//! * [`geometry`]: closest point on a triangle (Ericson 2005, *Real-Time Collision
//!   Detection*, §5.1.5) or a segment (§5.1.2) with barycentric weights, and the barycentric
//!   coordinates of a point's projection (§3.4).
//! * [`WallForceLaw`]: `F(d) = D_s [(r0/d)^p1 − (r0/d)^p2]/d` for `d < r0` (Monaghan 1994's
//!   Lennard-Jones-type boundary force), its strength from the named rule of
//!   [`SurfaceContactParameters`]: the energy barrier `U(d_stop)` is `safety_factor` (≥ 10)
//!   times `½ m v_ref²`, v_ref the largest wall speed the scene reaches.
//! * [`SurfaceContact`]: the force term: each liquid particle within r0 of the surface is
//!   pushed from the nearest point of the surface along `(x − c)/|x − c|`; the reaction goes
//!   to the element's corners by the barycentric weights of c (momentum conserved to
//!   round-off). A [`peristalsis_core::ForceTerm`] over [`SurfaceState`] (liquid then
//!   membrane accelerations), with a bucket grid over the elements.
//! * [`sweep`]: the swept crossing check of one step, [`CrossingGuard`] (sealed mode stops
//!   on the first crossing with a [`CrossingError`]; otherwise the count is an observable).
//!
//! # References
//! * C. Ericson, *Real-Time Collision Detection*, Morgan Kaufmann (2005), §3.4, §5.1.2, §5.1.5.
//! * J. J. Monaghan, "Simulating free surface flows with SPH", J. Comput. Phys. 110:399 (1994)
//!   (the boundary force `D[(r0/r)^p1 − (r0/r)^p2] r/r²`, p1 = 12, p2 = 4 there).
//! * J. J. Monaghan, J. B. Kajtar, "SPH particle boundary forces for arbitrary boundaries",
//!   Comput. Phys. Commun. 180:1811 (2009) (forces on the boundary from the fluid, equal and
//!   opposite, the design goal of the barycentric reaction here).
//! * X. Provot, "Collision and self-collision handling in cloth model dedicated to design
//!   garments", Graphics Interface 1997; R. Bridson, R. Fedkiw, J. Anderson, "Robust
//!   treatment of collisions, contact and friction for cloth animation", SIGGRAPH 2002 (the
//!   exact cubic coplanarity test that [`sweep`] linearises).

pub mod geometry;
mod grid;
mod law;
mod mesh;
pub(crate) mod pass;
pub mod sweep;
mod term;

pub use law::{SurfaceContactParameters, WallForceLaw};
pub use mesh::WallSurface;
pub use sweep::{swept_crossings, Crossing, CrossingError, CrossingGuard};
pub use term::{SurfaceContact, SurfaceHit, SurfaceState};

//! Coarse-graining: continuum fields from the particles (Goldhirsch 2010; Weinhart,
//! Thornton, Luding & Bokhove 2012), as in the seed paper §II.A and §III.B.
//!
//! Three independent axes, as in MercuryCG:
//! * the **kernel** φ ([`kernel`]): truncated Gaussian (width w, cut-off 3w, normalised
//!   over its support; the paper's choice, default w = the particle radius), Lucy,
//!   Heaviside;
//! * the **coordinate system** ([`geometry`]): Cartesian grids, or axisymmetric (r, z)
//!   rings averaged over the azimuth with cylindrical components (r, θ, z);
//! * the **fields** ([`fields`]): ρ, φ = ρ/ρ_p, P, V = P/ρ, the kinetic stress σ^k
//!   (fluctuations about the local V) and the contact stress σ^c (the exact line
//!   integral ∫₀¹ φ(r − r_i + s r_ij) ds, with the boundary term from a particle to its
//!   wall contact point).
//!
//! **Sign convention: compressive stress is positive** — σ^k = +Σ m v′⊗v′ φ,
//! σ^c = +Σ_pairs f_ij ⊗ r_ij ∫φ ds + Σ_walls f_ik ⊗ b_ik ∫φ ds — the opposite of the
//! paper's printed minus signs (tension positive); the kinetic pressure
//! p^k = Tr σ^k ≥ 0 is the paper's (also given: Tr σ^k / 3).
//!
//! Time averages ([`sampler`]) run over a window of the discharge, optionally over
//! the flowing intervals only; they are sampled on the fly by `silodem run` (a `[cg]`
//! table in the scene) or computed from particle dumps by `silodem cg DIR`
//! (`run::cg_dumps`; dumps hold no forces, so no contact stress there). Outputs
//! ([`output`]): CSV and VTK fields, the orifice profiles, Q_cg = −∫ P_z dA over z = 0
//! and ⟨p^k⟩ over the cylinder r < R, 0 < z < R with 95 % intervals, colour maps.

// `!(x > y)` is the idiom that also rejects NaN (as in the kernel); rewriting it loses that.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod error;
pub mod fields;
pub mod geometry;
pub mod kernel;
pub mod output;
pub mod sampler;
pub mod spec;

pub use error::CgError;
pub use fields::{probe, sample, Accumulator, Fields, MeanFields, Snapshot};
pub use geometry::{Geometry, Grid};
pub use kernel::{AnyKernel, Kernel, KernelKind};
pub use output::{draw_fields, write_all, write_fields, MAPS};
pub use sampler::{Bins, CgResults, CgState, Sample, Sampler, Site};
pub use spec::CgSpec;

/// A short description of an average for plot titles: f, D/d, samples, window.
pub fn label(frequency: f64, orifice_diameters: f64, samples: u64, flowing_only: bool) -> String {
    format!(
        "f = {frequency} Hz, D = {orifice_diameters:.1} d, {samples} samples{}",
        if flowing_only { ", flowing" } else { "" }
    )
}

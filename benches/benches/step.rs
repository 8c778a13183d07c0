//! Criterion benchmarks of the contact kernel and of whole steps.

use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use silodem_core::contact::{hertz_mindlin_force, ContactPoint};
use silodem_core::PairLaw;
use std::hint::black_box;

fn pair_kernel(c: &mut Criterion) {
    let law = PairLaw::new(3e9, 1e8, 0.9, 0.5);
    let point = ContactPoint {
        normal: DVec3::new(0.6, 0.0, 0.8),
        overlap: 1e-6,
        relative_velocity: DVec3::new(0.01, -0.02, -0.1),
        r_eff: 1.45e-3,
        reduced_mass: 1.35e-4,
    };
    c.bench_function("hertz_mindlin_force", |b| {
        let mut xi = DVec3::new(1e-7, 0.0, 0.0);
        b.iter(|| hertz_mindlin_force(black_box(&law), black_box(&point), Some(&mut xi), 1e-6))
    });
}

criterion_group!(benches, pair_kernel);
criterion_main!(benches);

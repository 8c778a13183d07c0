//! Criterion benchmarks: the pair kernel, the neighbour build and whole steps of the
//! packed paper silo (3 000 and 30 000 spheres, bottom rotating at 1 Hz), what each
//! contact model costs a step of the 3 000-sphere silo, and what a wall contact costs on
//! a mesh against the analytic shape of the same surface.
//! `cargo bench -p silodem-benches --bench step`.

use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use silodem_core::contact::{hertz_mindlin_force, ContactPoint};
use silodem_core::{Accumulation, PairLaw};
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

fn whole_steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    group.sample_size(10);
    for n in [3_000usize, 30_000] {
        for (name, mode) in [
            ("fixed", Accumulation::Fixed),
            ("float", Accumulation::Float),
        ] {
            let mut world = silodem_benches::packed_silo_mode(n, 1.0, 0.0, mode);
            world.run(50).unwrap();
            group.bench_function(format!("packed_silo_{n}_{name}"), |b| {
                b.iter(|| world.step().unwrap())
            });
        }
    }
    group.finish();
}

/// A step of the 3 000-sphere packed silo (R_c = 95 mm, bottom at 1 Hz) under each contact
/// law of [`silodem_benches::contact_laws`]. The ratio of a model's time to Hertz's is
/// what the model costs.
fn contact_models(c: &mut Criterion) {
    let mut group = c.benchmark_group("law");
    group.sample_size(10);
    for (name, law) in silodem_benches::contact_laws() {
        let mut world = silodem_benches::law_silo(law);
        group.bench_function(format!("packed_silo_3000_{name}"), |b| {
            b.iter(|| world.step().unwrap())
        });
    }
    group.finish();
}

/// Ten steps of spheres that each touch one wall and nothing else
/// ([`silodem_benches::wall_layer`]): the plane and the 45° hopper, analytic and as a
/// mesh, and the same spheres with no wall. A wall contact's cost is (time − time with no
/// wall) / (10 × contacts); `results/mesh-cost/` has the measured ratios.
fn wall_contacts(c: &mut Criterion) {
    let mut group = c.benchmark_group("walls");
    group.sample_size(20);
    for (name, wall) in silodem_benches::wall_layers() {
        let world = silodem_benches::wall_layer(wall);
        group.bench_function(format!("layer_10_steps_{name}"), |b| {
            b.iter_batched(
                || world.clone(),
                |mut w| {
                    w.run(10).unwrap();
                    w
                },
                criterion::BatchSize::SmallInput,
            )
        });
    }
    group.finish();
}

fn neighbour_build(c: &mut Criterion) {
    let mut group = c.benchmark_group("neighbours");
    group.sample_size(10);
    let world = silodem_benches::packed_silo(30_000, 1.0, 0.0);
    group.bench_function("rebuild_30000", |b| {
        b.iter_batched(
            || world.clone(),
            |mut w| {
                w.force_rebuild();
                w
            },
            criterion::BatchSize::LargeInput,
        )
    });
    group.finish();
}

criterion_group!(
    benches,
    pair_kernel,
    whole_steps,
    contact_models,
    wall_contacts,
    neighbour_build
);
criterion_main!(benches);

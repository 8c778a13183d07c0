//! The fast accumulation mode (plain f64 sums) exists to measure what determinism
//! costs. It must really be order-dependent — otherwise the fixed mode's invariance under
//! permutation would prove nothing — and it must still be the same physics.

use silodem::validate::{box_walls, paper_config, random_gas, PAPER_RADIUS};
use silodem_core::{Accumulation, ParticleInit, Plan, World};

fn pile(parts: &[ParticleInit], mode: Accumulation) -> World {
    let mut c = paper_config(2e-5, 0.6, 0.5, box_walls(0.04), 9.81, 2.0);
    c.materials[0].youngs_modulus = 3e6;
    c.contact = silodem_core::ContactModel::Effective {
        youngs_modulus: 3e6,
        shear_modulus: 1e5,
        restitution: 0.6,
        friction: 0.5,
    };
    let plan = Plan::for_particles(c, parts)
        .unwrap()
        .with_accumulation(mode);
    World::new(plan, parts).unwrap()
}

/// A dense lattice of slightly overlapping spheres of mixed radii (contacts from the
/// first step, several particles per neighbour cell).
fn lattice() -> Vec<ParticleInit> {
    let gas = random_gas(216, 0.98 * PAPER_RADIUS, PAPER_RADIUS, 0.5, 0.2, 21);
    let mut out = Vec::new();
    let spacing = 1.97 * PAPER_RADIUS;
    for (k, g) in gas.into_iter().enumerate() {
        let (x, y, z) = (k % 6, (k / 6) % 6, k / 36);
        let at = glam::DVec3::new(
            0.004 + x as f64 * spacing,
            0.004 + y as f64 * spacing,
            0.004 + z as f64 * spacing,
        );
        out.push(ParticleInit { position: at, ..g });
    }
    out
}

fn permutations() -> Vec<Vec<ParticleInit>> {
    let base = lattice();
    let mut out = vec![base.clone()];
    let mut rev = base.clone();
    rev.reverse();
    out.push(rev);
    let mut shuffled = base.clone();
    let n = shuffled.len();
    for k in 0..n {
        shuffled.swap(k, (k * 48271 + 7) % n);
    }
    out.push(shuffled);
    out
}

#[test]
fn float_sums_depend_on_storage_order_fixed_sums_do_not() {
    let orders = permutations();
    let run = |mode| -> Vec<u64> {
        orders
            .iter()
            .map(|p| {
                let mut w = pile(p, mode);
                w.run(3000).unwrap();
                assert!(
                    w.contact_count() > 50,
                    "too few contacts to test summation order"
                );
                w.state_hash()
            })
            .collect()
    };
    let fixed = run(Accumulation::Fixed);
    assert!(
        fixed.iter().all(|h| *h == fixed[0]),
        "fixed mode differs: {fixed:x?}"
    );
    let float = run(Accumulation::Float);
    assert!(
        float.iter().any(|h| *h != float[0]),
        "float mode gave the same bits for every order: {float:x?}"
    );
}

#[test]
fn float_mode_is_the_same_physics() {
    let parts = &permutations()[0];
    let mut a = pile(parts, Accumulation::Fixed);
    let mut b = pile(parts, Accumulation::Float);
    // Over a few hundred steps, before rounding differences grow chaotically, the two
    // modes agree to far better than any physical tolerance.
    a.run(300).unwrap();
    b.run(300).unwrap();
    let (ea, eb) = (a.energies().total(), b.energies().total());
    assert!((ea - eb).abs() <= 1e-9 * ea.abs(), "{ea} vs {eb}");
    assert_ne!(
        a.state_hash(),
        b.state_hash(),
        "the modes should differ in the last bits"
    );
}

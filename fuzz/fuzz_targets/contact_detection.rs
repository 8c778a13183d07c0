//! Contact detection: the cell grid + Verlet list finds exactly the contacts an O(N²)
//! search finds, for arbitrary configurations (mixed radii, shared centres, cell
//! boundaries, far from the origin, a box periodic along x, y, both or neither: the
//! nearest image of every pair), also after a few steps of fast motion, under each
//! contact law (Hertz or the linear spring, with or without rolling resistance on
//! spinning spheres — a constant couple or a spring with history — with or without
//! cohesion), which must leave every state finite.
#![no_main]

mod common;

use common::Bytes;
use glam::DVec3;
use libfuzzer_sys::fuzz_target;
use silodem::validate::{cdt_law, paper_config};
use silodem_core::world::pair_overlap;
use silodem_core::{
    CohesionModel, NormalModel, ParticleInit, Period, Periodic, Plan, RollingModel,
    TangentialModel, World,
};
use std::collections::BTreeSet;

fn contacts(w: &World, brute: bool) -> BTreeSet<(u32, u32)> {
    let p = w.particles();
    let mut out = BTreeSet::new();
    let mut add = |a: usize, b: usize| {
        let image = w.images().image_near(&p.pos[b], &p.pos[a]);
        if pair_overlap(&p.pos[a], &image, p.radius[a], p.radius[b]).is_some() {
            out.insert((p.id[a].min(p.id[b]), p.id[a].max(p.id[b])));
        }
    };
    if brute {
        for a in 0..w.len() {
            for b in a + 1..w.len() {
                add(a, b);
            }
        }
    } else {
        for &[a, b] in w.candidate_pairs() {
            add(a as usize, b as usize);
        }
    }
    out
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data);
    let offset = [0.0, 1000.0, -1500.0][b.u8() as usize % 3];
    // Which axes repeat, the box being [0, 3 cm) there.
    let axes = b.u8() % 4;
    // Bit 0: the linear law (k_n = 1e4 N/m); bit 1: rolling resistance (μ_r = 0.3), CDT
    // or, with bit 3, EPSD2's spring with its torque history; bit 2: SJKR cohesion
    // (k_c = 1e6 J/m³); bit 4: the crossed tangential spring (below).
    let law = b.u8() % 32;
    let n = 2 + b.u8() as usize % 62;
    let mut parts = Vec::new();
    for k in 0..n {
        if b.is_empty() {
            break;
        }
        let r = b.unit(0.0005, 0.003);
        let x = DVec3::new(b.unit(0.0, 0.03), b.unit(0.0, 0.03), b.unit(0.0, 0.03));
        let v = DVec3::new(b.unit(-3.0, 3.0), b.unit(-3.0, 3.0), b.unit(-3.0, 3.0));
        parts.push(ParticleInit {
            velocity: v,
            angular_velocity: v * 300.0,
            ..ParticleInit::at_rest(k as u32, r, x + DVec3::splat(offset))
        });
    }
    if parts.len() < 2 {
        return;
    }
    let mut c = paper_config(1e-7, 0.9, 0.5, vec![], 0.0, 6.0);
    c.origin = DVec3::splat(offset);
    c.law = cdt_law(if law & 2 != 0 { 0.3 } else { 0.0 });
    if law & 10 == 10 {
        c.law.rolling = RollingModel::Epsd2 { friction: 0.3 };
    }
    if law & 4 != 0 {
        c.law.cohesion = CohesionModel::Sjkr {
            energy_density: 1e6,
        };
    }
    if law & 1 != 0 {
        c.law.normal = NormalModel::Hooke {
            stiffness: 1e4,
            tangential_ratio: 2.0 / 7.0,
        };
    }
    // Bit 4: the other normal law's tangential spring (Hertz + a linear k_t, Hooke +
    // Mindlin's).
    if law & 16 != 0 {
        c.law.tangential = if law & 1 != 0 {
            TangentialModel::Mindlin
        } else {
            TangentialModel::Linear { stiffness: 1e4 }
        };
    }
    let period = Some(Period {
        low: 0.0,
        length: 0.03,
    });
    c.periodic = Periodic {
        x: period.filter(|_| axes & 1 != 0),
        y: period.filter(|_| axes & 2 != 0),
    };
    let Ok(plan) = Plan::for_particles(c, &parts) else {
        return;
    };
    let Ok(mut w) = World::new(plan, &parts) else {
        return;
    };
    assert_eq!(contacts(&w, false), contacts(&w, true));
    for _ in 0..5 {
        if w.run(20).is_err() {
            return;
        }
        assert_eq!(contacts(&w, false), contacts(&w, true));
        for k in 0..w.len() {
            let state = [w.position(k), w.velocity(k), w.angular_velocity(k)];
            assert!(
                state.iter().all(|v| v.is_finite()),
                "particle {k}: {state:?}"
            );
        }
    }
});

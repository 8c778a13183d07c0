//! Numerical stability at the extremes: each case either runs stably (finite state, the
//! physics still recognisable) or is refused with a clear error — never a NaN, never a
//! panic, never an endless loop.

use glam::DVec3;
use silodem::validate::{
    box_walls, cdt_law, epsd2_law, floor, gas_in_cylinder, paper_config, paper_rest_overlap,
    random_gas, silo_walls, sjkr_law, PAPER_RADIUS,
};
use silodem_core::{
    Config, ContactLaw, ContactModel, FrequencySchedule, NormalModel, ParticleInit, Plan,
    StepError, TangentialModel, World,
};

const R: f64 = PAPER_RADIUS;

fn with_material(mut c: Config, y: f64, e: f64, mu: f64) -> Config {
    c.materials[0].youngs_modulus = y;
    c.contact = ContactModel::Effective {
        youngs_modulus: y,
        shear_modulus: y / 30.0,
        restitution: e,
        friction: mu,
    };
    c
}

fn finite(w: &World) -> bool {
    (0..w.len()).all(|k| {
        w.position(k).is_finite() && w.velocity(k).is_finite() && w.angular_velocity(k).is_finite()
    })
}

/// dt = the plan's bound for this material, times `fraction` (read from a plan at
/// dt = 1e-9 s: below every bound here, and fine enough that the plan's force unit stays
/// below 2^-16 of a sphere's weight, which a probe at 1e-12 s is refused for).
fn world_at(config: Config, parts: &[ParticleInit], fraction: f64) -> World {
    let probe = Plan::for_particles(
        Config {
            dt: 1e-9,
            ..config.clone()
        },
        parts,
    )
    .unwrap();
    let dt = probe.times.dt_max * fraction;
    World::new(
        Plan::for_particles(Config { dt, ..config }, parts).unwrap(),
        parts,
    )
    .unwrap()
}

/// Restitution of a head-on collision at relative speed v.
fn restitution(y: f64, e: f64, v: f64, fraction: f64) -> f64 {
    let c = with_material(paper_config(1.0, e, 0.5, vec![], 0.0, v), y, e, 0.5);
    restitution_under(c, v, fraction)
}

/// Restitution of a head-on collision at relative speed v under `c`, at `fraction` of
/// its dt bound.
fn restitution_under(c: Config, v: f64, fraction: f64) -> f64 {
    let a = ParticleInit {
        velocity: DVec3::new(0.5 * v, 0.0, 0.0),
        ..ParticleInit::at_rest(0, R, DVec3::new(-1.01 * R, 0.0, 0.0))
    };
    let b = ParticleInit {
        velocity: DVec3::new(-0.5 * v, 0.0, 0.0),
        ..ParticleInit::at_rest(1, R, DVec3::new(1.01 * R, 0.0, 0.0))
    };
    let mut w = world_at(c, &[a, b], fraction);
    let mut touched = false;
    for _ in 0..10_000_000 {
        w.step().unwrap();
        assert!(finite(&w));
        if w.contact_count() > 0 {
            touched = true;
        } else if touched {
            break;
        }
    }
    assert!(touched);
    let (i, j) = (w.index_of(0).unwrap(), w.index_of(1).unwrap());
    (w.velocity(j).x - w.velocity(i).x) / v
}

#[test]
fn time_step_at_the_stability_bound() {
    // At dt = min(0.1 t_H, 0.2 t_R) a collision is still resolved in ~10 steps.
    let e = restitution(3e9, 0.9, 1.0, 1.0);
    eprintln!("dt at the bound: e = {e:.5} (e_n = 0.9)");
    assert!((e - 0.9).abs() < 0.05, "e = {e}");
    // A falling pile at the bound stays finite.
    let parts = random_gas(60, 0.8 * R, R, 0.03, 1.0, 4);
    let c = paper_config(1.0, 0.5, 0.5, box_walls(0.03), 9.81, 2.0);
    let mut w = world_at(c, &parts, 1.0);
    w.run(20_000).unwrap();
    assert!(finite(&w));
}

#[test]
fn youngs_modulus_from_1e5_to_1e11() {
    for y in [1e5, 1e7, 1e9, 1e11] {
        let e = restitution(y, 0.9, 1.0, 0.5);
        eprintln!("Y = {y:e} Pa: e = {e:.6} (e_n = 0.9)");
        assert!((e - 0.9).abs() < 0.02, "Y = {y}: e = {e}");
    }
}

#[test]
fn the_linear_law_from_10_to_1e7_newtons_a_metre() {
    // k_n = 10 N/m at 0.1 m/s overlaps by 13 % of a radius at the deepest; 1e7 N/m at
    // 1 m/s by 0.1 %. The linear law's restitution does not depend on k or v.
    for (k, v) in [(10.0, 0.1), (1e4, 1.0), (1e7, 1.0)] {
        let c = Config {
            law: ContactLaw {
                normal: NormalModel::Hooke {
                    stiffness: k,
                    tangential_ratio: 2.0 / 7.0,
                },
                ..ContactLaw::default()
            },
            ..paper_config(1.0, 0.9, 0.5, vec![], 0.0, v)
        };
        let e = restitution_under(c, v, 0.5);
        eprintln!("Hooke k_n = {k:e} N/m, v = {v} m/s: e = {e:.6} (e_n = 0.9)");
        assert!((e - 0.9).abs() < 0.02, "k = {k}: e = {e}");
    }
}

#[test]
fn cohesion_from_none_to_two_thousand_times_the_weight() {
    // A pile of the paper's spheres (Y = 3 GPa) falling into a closed box, for k_c = 0 to
    // 1e8 J/m³: at 1e8 two spheres hold with about 1800 times a sphere's weight (a sphere
    // on a wall with 7300; validate::sjkr_pull_off) at a resting overlap of 1.2 % of r.
    // Every state stays finite, and the pile loses kinetic energy. The silo whose bed
    // hangs over the orifice is std-runner/tests/laws.rs's clog.
    for k_c in [0.0, 1e4, 1e6, 1e8] {
        let parts = random_gas(60, 0.8 * R, R, 0.03, 1.0, 4);
        let c = Config {
            law: sjkr_law(k_c),
            ..paper_config(1.0, 0.5, 0.5, box_walls(0.03), 9.81, 2.0)
        };
        let mut w = world_at(c, &parts, 0.5);
        let start: f64 = (0..w.len()).map(|k| w.velocity(k).length_squared()).sum();
        w.run(40_000).unwrap();
        assert!(finite(&w), "k_c = {k_c:e}: pile");
        let end: f64 = (0..w.len()).map(|k| w.velocity(k).length_squared()).sum();
        eprintln!("SJKR k_c = {k_c:e} J/m³: Σv² {start:.3e} -> {end:.3e} m²/s²");
        assert!(end < start, "k_c = {k_c:e}: Σv² {start} -> {end}");
    }
}

#[test]
fn rolling_resistance_from_zero_to_one() {
    // A pile falling into a box and a sphere launched rolling (μ = 1, enough to roll
    // without slipping under any μ_r ≤ 7/5 μ), for μ_r = 0, 1e-3 and 1, under CDT's couple
    // and EPSD2's spring: finite; at μ_r = 1 the sphere stops after 7 v0²/(10 g) (the
    // torque μ_r m g r as strong as it can be), and the pile at rest stays finite (under
    // CDT though its spheres' spins flip every step).
    type Law = fn(f64) -> silodem_core::ContactLaw;
    let laws: [(&str, Law); 2] = [("CDT", cdt_law), ("EPSD2", epsd2_law)];
    for (name, law) in laws {
        for mu_r in [0.0, 1e-3, 1.0] {
            let parts = random_gas(60, 0.8 * R, R, 0.03, 1.0, 4);
            let c = Config {
                law: law(mu_r),
                ..paper_config(1.0, 0.5, 0.5, box_walls(0.03), 9.81, 2.0)
            };
            let mut w = world_at(c, &parts, 0.5);
            w.run(40_000).unwrap();
            assert!(finite(&w), "{name} μ_r = {mu_r}: pile");
            let delta = paper_rest_overlap();
            let p = ParticleInit {
                velocity: DVec3::new(1.0, 0.0, 0.0),
                angular_velocity: DVec3::new(0.0, 1.0 / R, 0.0),
                ..ParticleInit::at_rest(0, R, DVec3::new(0.0, 0.0, R - delta))
            };
            let c = Config {
                law: law(mu_r),
                ..paper_config(2e-6, 0.5, 1.0, vec![floor(None)], 9.81, 1.0)
            };
            let mut w = World::new(Plan::for_particles(c, &[p]).unwrap(), &[p]).unwrap();
            w.run(100_000).unwrap();
            assert!(finite(&w), "{name} μ_r = {mu_r}: rolling sphere");
            let x = w.position(0).x;
            eprintln!("{name} μ_r = {mu_r}: after 0.2 s the sphere is at x = {x:.5} m");
            if mu_r == 1.0 {
                let stop = 7.0 / (10.0 * 9.81);
                assert!(
                    (x - stop).abs() < 0.005 * stop,
                    "{name} μ_r = 1: x = {x}, want {stop}"
                );
            }
        }
    }
}

#[test]
fn a_tangential_spring_from_one_newton_a_metre_to_the_one_that_bounds_the_step() {
    // Hertz with a linear k_t of 1 N/m (a sticking sphere oscillates at 18 Hz) and of
    // 1e6 N/m (whose half period π √(m_r/(3.5 k_t)) bounds the step, below Hertz's), and
    // Hooke (k_n = 1e4 N/m) with Mindlin's: a pile falling into a box stays finite, and a
    // sphere set down sliding at v₀ = 0.5 m/s without spin ends rolling at 5/7 v₀ whatever
    // the spring (the angular momentum about the contact point is kept). At 1 N/m the
    // damping γ_t = √(4G/Y) γ_n overdamps the spring 37 times (ζ = 3.5 γ_t/(2 m ω₀)): the
    // slip creeps out at ω₀/(2ζ) = 1.5 /s, so that sphere is watched for 5 s.
    let laws = [
        (
            "Hertz + linear k_t = 1 N/m",
            TangentialModel::Linear { stiffness: 1.0 },
            None,
            5.0,
        ),
        (
            "Hertz + linear k_t = 1e6 N/m",
            TangentialModel::Linear { stiffness: 1e6 },
            None,
            0.5,
        ),
        ("Hooke + Mindlin", TangentialModel::Mindlin, Some(1e4), 0.5),
    ];
    for (name, tangential, hooke, watched) in laws {
        let law = ContactLaw {
            tangential,
            normal: hooke.map_or(NormalModel::Hertz, |stiffness| NormalModel::Hooke {
                stiffness,
                tangential_ratio: 2.0 / 7.0,
            }),
            ..ContactLaw::default()
        };
        let parts = random_gas(60, 0.8 * R, R, 0.03, 1.0, 4);
        let c = Config {
            law,
            ..paper_config(1.0, 0.5, 0.5, box_walls(0.03), 9.81, 2.0)
        };
        let mut w = world_at(c, &parts, 0.5);
        let dt = w.plan().config.dt;
        w.run((0.08 / dt) as u64).unwrap();
        assert!(finite(&w), "{name}: pile");
        let (v0, delta) = (
            0.5,
            if hooke.is_some() {
                0.0
            } else {
                paper_rest_overlap()
            },
        );
        let p = ParticleInit {
            velocity: DVec3::new(v0, 0.0, 0.0),
            ..ParticleInit::at_rest(0, R, DVec3::new(0.0, 0.0, R - delta))
        };
        let c = Config {
            law,
            ..paper_config(1.0, 0.5, 0.5, vec![floor(None)], 9.81, 1.0)
        };
        let mut w = world_at(c, &[p], 0.5);
        let dt = w.plan().config.dt;
        w.run((watched / dt) as u64).unwrap();
        assert!(finite(&w), "{name}: sliding sphere");
        let v = w.velocity(0).x;
        eprintln!(
            "{name}: dt = {dt:.3e} s, after {watched} s v = {v:.6} m/s (5/7 v₀ = {:.6})",
            5.0 / 7.0 * v0
        );
        assert!((v / (5.0 / 7.0 * v0) - 1.0).abs() < 0.01, "{name}: v = {v}");
    }
}

#[test]
fn restitution_near_one_and_very_small() {
    let e = restitution(3e9, 0.999_999, 1.0, 0.2);
    eprintln!("e_n = 0.999999: e = {e:.7}");
    assert!((e - 0.999_999).abs() < 0.002, "{e}");
    let e = restitution(3e9, 0.05, 1.0, 0.2);
    eprintln!("e_n = 0.05: e = {e:.5}");
    assert!((e - 0.05).abs() < 0.01, "{e}");
}

#[test]
fn friction_zero_and_ten() {
    for mu in [0.0, 10.0] {
        let delta = paper_rest_overlap();
        let p = ParticleInit {
            velocity: DVec3::new(1.0, 0.0, 0.0),
            ..ParticleInit::at_rest(0, R, DVec3::new(0.0, 0.0, R - delta))
        };
        let mut w = World::new(
            Plan::for_particles(
                paper_config(2e-6, 0.5, mu, vec![floor(None)], 9.81, 1.0),
                &[p],
            )
            .unwrap(),
            &[p],
        )
        .unwrap();
        w.run(20_000).unwrap();
        assert!(finite(&w));
        let v = w.velocity(0).x;
        if mu == 0.0 {
            assert!((v - 1.0).abs() < 1e-9, "frictionless sphere slowed to {v}");
        } else {
            // Sticks almost at once and rolls at 5/7 v0.
            assert!((v - 5.0 / 7.0).abs() < 0.01, "μ = 10: v = {v}");
        }
    }
}

#[test]
fn particles_created_half_a_radius_into_each_other_or_at_the_same_centre() {
    for gap in [1.5 * R, 0.0] {
        let a = ParticleInit::at_rest(0, R, DVec3::ZERO);
        let b = ParticleInit::at_rest(1, R, DVec3::new(0.0, 0.0, gap));
        let c = paper_config(1e-7, 0.9, 0.5, vec![], 0.0, 5.0);
        let plan = Plan::for_particles(c, &[a, b]).unwrap();
        match World::new(plan, &[a, b]) {
            Err(e) => assert!(e.to_string().contains("initial forces"), "{e}"),
            Ok(mut w) => {
                let mut outcome: Result<(), StepError> = Ok(());
                for _ in 0..20_000 {
                    outcome = w.step();
                    if outcome.is_err() {
                        break;
                    }
                }
                match outcome {
                    Ok(()) => {
                        assert!(finite(&w));
                        // They pushed each other apart (along z when the centres coincided).
                        let d = (w.position(1) - w.position(0)).length();
                        assert!(d > 2.0 * R, "still overlapping: {d}");
                    }
                    Err(e) => assert!(!e.to_string().is_empty()),
                }
            }
        }
    }
}

#[test]
fn a_silo_a_kilometre_from_the_origin() {
    let origin = DVec3::new(1000.0, -1000.0, 1000.0);
    let walls = silo_walls(
        0.02,
        0.015,
        [0.0, 0.0],
        false,
        Some(FrequencySchedule::Constant(1.0)),
    );
    let mut c = paper_config(1.5e-6, 0.9, 0.5, walls, 9.81, 2.0);
    c.origin = origin;
    let parts: Vec<ParticleInit> = gas_in_cylinder(80, 0.8 * R, R, 0.028, 0.3, 2, 0.02)
        .into_iter()
        .map(|p| ParticleInit {
            position: p.position + origin,
            ..p
        })
        .collect();
    let mut w = World::new(Plan::for_particles(c, &parts).unwrap(), &parts).unwrap();
    let mut contacts = 0;
    for _ in 0..40 {
        w.run(1000).unwrap();
        contacts = contacts.max(w.contact_count());
    }
    assert!(finite(&w));
    assert!(contacts > 0);
}

#[test]
fn a_resting_packing_for_a_million_steps_does_not_drift() {
    // 4 × 4 × 3 equal soft spheres filling a box of side 8 r: once settled nothing can
    // move, and 1e6 further steps must not make anything creep.
    let mut parts = Vec::new();
    for k in 0..48u32 {
        let (i, j, l) = (k % 4, (k / 4) % 4, k / 16);
        let at = DVec3::new(
            R + 2.0 * R * i as f64,
            R + 2.0 * R * j as f64,
            R + 2.0 * R * l as f64,
        );
        parts.push(ParticleInit::at_rest(k, R, at));
    }
    let c = with_material(
        paper_config(1.0, 0.3, 0.5, box_walls(8.0 * R), 9.81, 1.0),
        3e6,
        0.3,
        0.5,
    );
    let mut w = world_at(c, &parts, 0.5);
    let settle = (0.3 / w.plan().config.dt) as u64;
    w.run(settle).unwrap();
    let before: Vec<DVec3> = (0..w.len()).map(|k| w.position(k)).collect();
    let ids: Vec<u32> = w.particles().id.clone();
    w.run(1_000_000).unwrap();
    assert!(finite(&w));
    let mut worst: f64 = 0.0;
    for (k, id) in ids.iter().enumerate() {
        let now = w.position(w.index_of(*id).unwrap());
        worst = worst.max((now - before[k]).length());
    }
    eprintln!(
        "resting packing: largest displacement over 1e6 steps {worst:e} m, mean KE {:e} J",
        w.mean_kinetic_energy()
    );
    assert!(
        worst < 1e-9,
        "a resting particle moved {worst} m in 1e6 steps"
    );
    assert!(
        w.mean_kinetic_energy() < 1e-15,
        "KE {}",
        w.mean_kinetic_energy()
    );
}

#[test]
fn bottom_spinning_at_ten_hertz() {
    let walls = silo_walls(
        0.03,
        0.0,
        [0.0, 0.0],
        true,
        Some(FrequencySchedule::Constant(10.0)),
    );
    let parts: Vec<ParticleInit> = random_gas(60, 0.8 * R, R, 0.04, 0.0, 5)
        .into_iter()
        .map(|p| ParticleInit {
            position: p.position - DVec3::new(0.02, 0.02, 0.0),
            ..p
        })
        .filter(|p| p.position.truncate().length() < 0.03 - p.radius)
        .collect();
    let c = paper_config(1.5e-6, 0.9, 0.5, walls, 9.81, 3.0);
    let mut w = World::new(Plan::for_particles(c, &parts).unwrap(), &parts).unwrap();
    w.run(100_000).unwrap();
    assert!(finite(&w));
    // The spheres are swept round: net angular momentum about z in the plate's sense.
    let lz: f64 = (0..w.len())
        .map(|k| {
            let x = w.relative_position(k);
            let v = w.velocity(k);
            x.x * v.y - x.y * v.x
        })
        .sum();
    assert!(lz > 0.0, "L_z = {lz}");
}

/// A big sphere buried in 60 small ones owns more springs than any fixed-capacity list
/// held before (24): the history lives beside the candidate pairs, so nothing overflows,
/// and its springs survive storage changes (a removal detaches and re-attaches them).
#[test]
fn a_crowded_particle_owns_any_number_of_springs() {
    let big = 4.0 * R;
    let mut parts = vec![ParticleInit::at_rest(0, big, DVec3::new(0.0, 0.0, 0.0))];
    // Small spheres on a Fibonacci sphere just touching the big one, pressed inwards.
    let n = 60;
    for k in 0..n {
        let z = 1.0 - (2.0 * k as f64 + 1.0) / n as f64;
        let phi = k as f64 * 2.399_963_229_728_653;
        let s = (1.0 - z * z).sqrt();
        let dir = DVec3::new(s * phi.cos(), s * phi.sin(), z);
        parts.push(ParticleInit {
            velocity: dir * -0.01,
            ..ParticleInit::at_rest(k + 1, R, dir * (big + R * 0.99))
        });
    }
    let mut c = with_material(paper_config(1.0, 0.9, 0.5, vec![], 0.0, 1.0), 3e7, 0.9, 0.5);
    c.gravity = DVec3::ZERO;
    let mut w = world_at(c, &parts, 0.5);
    w.run(5).unwrap();
    let slot = w.index_of(0).unwrap();
    let owned = w.springs(slot).len();
    assert!(owned > 24, "the big sphere owns only {owned} springs");
    let before = w.spring_count();
    let gone_slot = w.index_of(n).unwrap();
    let gone_pos = w.position(gone_slot);
    // Springs of the sphere that leaves (as owner or partner): the big one holds one.
    let with_gone = (0..w.len())
        .flat_map(|k| {
            let id = w.particles().id[k];
            w.springs(k)
                .into_iter()
                .filter(move |s| id == n || s.key == n)
        })
        .count();
    assert!(with_gone >= 1, "the leaving sphere touches the big one");
    let mut out = Vec::new();
    // Remove one small sphere: storage changes, the others keep their springs, and the
    // springs of or with the one removed are gone.
    w.remove_where(|w, k| w.particles().id[k] == n, &mut out);
    assert_eq!(out.len(), 1);
    assert_eq!(
        w.spring_count(),
        before - with_gone,
        "every other detached spring is kept until the next build"
    );
    // Its id comes back at once, at the same place (recycling): a new particle, without
    // the old one's history.
    w.insert(&ParticleInit::at_rest(n, R, gone_pos)).unwrap();
    let big = w.index_of(0).unwrap();
    assert!(w.springs(big).iter().all(|s| s.key != n));
    w.run(1).unwrap();
    assert!(w.springs(w.index_of(0).unwrap()).len() >= owned - 1);
    assert!(finite(&w));
}

/// The integer momenta are sized for 64 × the scene's impact velocity (4–8× to spare):
/// a sphere that falls far past that stops the run with an error naming it, at a speed
/// within the promised range, instead of wrapping; a sphere that starts past the range is
/// refused with its field; and a scene whose units would be too coarse (a step so short
/// that the momentum range forces a force unit above 2^-16 of the weight) is refused
/// with the time step it needs.
#[test]
fn momenta_beyond_the_planned_range_stop_the_run_and_too_fine_a_step_is_refused() {
    let impact = 1.0;
    let g = 2.0e4;
    let c = paper_config(1e-6, 0.9, 0.5, vec![], g, impact);
    let one = [ParticleInit::at_rest(7, R, DVec3::ZERO)];
    let plan = Plan::for_particles(c.clone(), &one).unwrap();
    let mut w = World::new(plan, &one).unwrap();
    let mut last = 0.0;
    let err = loop {
        match w.step() {
            Ok(()) => last = w.velocity(0).length(),
            Err(e) => break e,
        }
        assert!(w.steps() < 10_000_000, "no stop at {last} m/s");
    };
    assert_eq!(err, StepError::RunawayParticle { id: 7 });
    eprintln!("free fall under {g} m/s^2 stopped at {last:.1} m/s (impact velocity {impact} m/s)");
    assert!(last.is_finite() && last >= 4.0 * 64.0 * impact && last <= 8.0 * 64.0 * impact);

    let fast = [ParticleInit {
        velocity: DVec3::new(0.0, 0.0, -300.0),
        ..ParticleInit::at_rest(3, R, DVec3::ZERO)
    }];
    let plan = Plan::for_particles(c.clone(), &fast).unwrap();
    let e = World::new(plan, &fast).unwrap_err();
    assert_eq!(e.field, "particles[id=3].velocity[2]", "{e}");

    let earth = Config {
        dt: 1e-13,
        gravity: DVec3::new(0.0, 0.0, -9.81),
        ..c
    };
    let e = Plan::for_particles(earth, &one).unwrap_err();
    assert_eq!(e.field, "dt", "{e}");
    assert!(e.allowed.contains("dt >="), "{e}");
}

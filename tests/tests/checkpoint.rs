//! Checkpoints: restarting after k steps gives the uninterrupted hash at step n, and a
//! corrupted, truncated, wrong-version or wrong-scene image is a clear error, never a
//! panic or a silently different run.

use silodem::validate::{gas_in_cylinder, paper_config, silo_walls, PAPER_RADIUS};
use silodem_core::checkpoint::CheckpointError;
use silodem_core::{FrequencySchedule, ParticleInit, Plan, World};

fn plan_and_particles(track_orientation: bool) -> (Plan, Vec<ParticleInit>) {
    let walls = silo_walls(
        0.03,
        0.015,
        [0.003, 0.0],
        true,
        Some(FrequencySchedule::Constant(2.0)),
    );
    let mut c = paper_config(1.5e-6, 0.9, 0.5, walls, 9.81, 2.0);
    c.track_orientation = track_orientation;
    let parts = gas_in_cylinder(120, 0.8 * PAPER_RADIUS, PAPER_RADIUS, 0.04, 0.5, 5, 0.03);
    (Plan::for_particles(c, &parts).unwrap(), parts)
}

#[test]
fn restart_after_k_steps_gives_the_uninterrupted_hash() {
    for orientation in [false, true] {
        let (plan, parts) = plan_and_particles(orientation);
        let n = 1200;
        let mut reference = World::new(plan.clone(), &parts).unwrap();
        reference.run(400).unwrap();
        reference.set_plugged(false);
        reference.run(n - 400).unwrap();
        for k in [1, 250, 400, 777] {
            let mut w = World::new(plan.clone(), &parts).unwrap();
            w.run(k.min(400)).unwrap();
            if k > 400 {
                w.set_plugged(false);
                w.run(k - 400).unwrap();
            }
            let image = w.checkpoint(b"runner state");
            let (mut r, extra) = World::restore(plan.clone(), &image).unwrap();
            assert_eq!(extra, b"runner state");
            assert_eq!(
                r.state_hash(),
                w.state_hash(),
                "restored state differs at k = {k}"
            );
            if k < 400 {
                r.run(400 - k).unwrap();
                r.set_plugged(false);
                r.run(n - 400).unwrap();
            } else {
                r.run(n - k).unwrap();
            }
            assert_eq!(r.state_hash(), reference.state_hash(), "k = {k}");
        }
    }
}

#[test]
fn damaged_images_are_clear_errors() {
    let (plan, parts) = plan_and_particles(false);
    let mut w = World::new(plan.clone(), &parts).unwrap();
    w.run(50).unwrap();
    let image = w.checkpoint(&[]);

    let mut flipped = image.clone();
    flipped[100] ^= 0x10;
    assert!(matches!(
        World::restore(plan.clone(), &flipped),
        Err(CheckpointError::ChecksumMismatch { .. })
    ));

    for cut in [0, 5, 11, 19, 200, image.len() - 1] {
        let e = World::restore(plan.clone(), &image[..cut]).unwrap_err();
        assert!(
            matches!(
                e,
                CheckpointError::Truncated
                    | CheckpointError::BadMagic
                    | CheckpointError::ChecksumMismatch { .. }
            ),
            "cut {cut}: {e}"
        );
    }

    let mut version = image.clone();
    version[8] = 99;
    let e = World::restore(plan.clone(), &version).unwrap_err();
    assert_eq!(e, CheckpointError::UnsupportedVersion(99));
    assert!(e.to_string().contains("version 99"));

    assert_eq!(
        World::restore(plan.clone(), b"not a checkpoint at all").unwrap_err(),
        CheckpointError::BadMagic
    );

    // Same particles, different physics: refused.
    let mut other = plan.config.clone();
    other.dt = 1.0e-6;
    let other = Plan::for_particles(other, &parts).unwrap();
    assert_eq!(
        World::restore(other, &image).unwrap_err(),
        CheckpointError::SceneMismatch
    );
}

/// A checkpoint in format 1 (springs as `n u8, n × (key, stamp, ξ)`, written by builds
/// before the contact history moved beside the candidate lists) still restores, and the
/// run continues with the bits of an uninterrupted one. The image is written here from
/// the documented layout (core/src/checkpoint.rs), springs deliberately unsorted.
#[test]
fn a_format_1_checkpoint_still_resumes_with_the_same_bits() {
    use silodem_core::checkpoint::{checksum, config_fingerprint, MAGIC, VERSION_1};
    let (plan, parts) = plan_and_particles(false);
    let mut reference = World::new(plan.clone(), &parts).unwrap();
    reference.run(300).unwrap();
    let mut w = World::new(plan.clone(), &parts).unwrap();
    w.run(150).unwrap();
    assert!(
        w.spring_count() > 0,
        "the scene must have springs to carry over"
    );
    let mut b: Vec<u8> = Vec::new();
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&VERSION_1.to_le_bytes());
    b.extend_from_slice(&config_fingerprint(&plan.config).to_le_bytes());
    b.extend_from_slice(&w.steps().to_le_bytes());
    b.extend_from_slice(&(w.walls().len() as u32).to_le_bytes());
    for wall in w.walls() {
        let plugged = matches!(wall.shape, silodem_core::WallShape::Bottom(p) if p.plugged);
        b.push(plugged as u8);
        let (tag, f) = match wall.rotation {
            None => (0u8, 0.0),
            Some(FrequencySchedule::Constant(f)) => (1, f),
            Some(other) => panic!("scene uses {other:?}"),
        };
        b.push(tag);
        for x in [f, 0.0, 0.0] {
            b.extend_from_slice(&f64::to_bits(x).to_le_bytes());
        }
    }
    let models = plan.models;
    b.push(models.orientation as u8 | (models.tangential as u8) << 1);
    let states = w.states();
    b.extend_from_slice(&(states.len() as u64).to_le_bytes());
    for r in &states {
        b.extend_from_slice(&r.id.to_le_bytes());
        b.extend_from_slice(&r.material.to_le_bytes());
        b.extend_from_slice(&r.radius.to_bits().to_le_bytes());
        for x in r.pos {
            b.extend_from_slice(&x.to_le_bytes());
        }
        for v in [r.mom, r.ang, r.force, r.torque] {
            for x in v {
                b.extend_from_slice(&x.to_le_bytes());
            }
        }
        b.push(r.springs.len() as u8);
        for s in r.springs.iter().rev() {
            b.extend_from_slice(&s.key.to_le_bytes());
            b.extend_from_slice(&(w.steps() as u32).to_le_bytes());
            for x in s.xi.to_array() {
                b.extend_from_slice(&x.to_bits().to_le_bytes());
            }
        }
    }
    b.extend_from_slice(&0u64.to_le_bytes());
    let sum = checksum(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    let (mut r, extra) = World::restore(plan.clone(), &b).unwrap();
    assert!(extra.is_empty());
    assert_eq!(r.state_hash(), w.state_hash());
    r.run(150).unwrap();
    assert_eq!(r.state_hash(), reference.state_hash());
}

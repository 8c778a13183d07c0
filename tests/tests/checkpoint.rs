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

/// A checkpoint of formats 1 and 2 (i128 momenta in the fixed units of builds up to
/// d46e1a0) cannot continue with its bits on this build: it is refused, and the message
/// says which build resumes it. A plan whose units differ from the image's is refused too.
#[test]
fn an_older_format_or_other_units_are_refused_with_advice() {
    use silodem_core::checkpoint::{checksum, VERSION};
    let (plan, parts) = plan_and_particles(false);
    let mut w = World::new(plan.clone(), &parts).unwrap();
    w.run(50).unwrap();
    let image = w.checkpoint(&[]);
    assert_eq!(VERSION, 3);
    for old in [1u32, 2] {
        let mut b = image.clone();
        b[8..12].copy_from_slice(&old.to_le_bytes());
        let n = b.len() - 8;
        let sum = checksum(&b[..n]);
        b[n..].copy_from_slice(&sum.to_le_bytes());
        let e = World::restore(plan.clone(), &b).unwrap_err();
        assert_eq!(e, CheckpointError::UnsupportedVersion(old));
        let text = e.to_string();
        assert!(text.contains("d46e1a0") && text.contains("i128"), "{text}");
    }
    // The units sit after the magic, the version and the fingerprint.
    let mut b = image.clone();
    let bits = i32::from_le_bytes(b[20..24].try_into().unwrap());
    assert_eq!(bits, plan.units.force_bits);
    b[20..24].copy_from_slice(&(bits - 1).to_le_bytes());
    let n = b.len() - 8;
    let sum = checksum(&b[..n]);
    b[n..].copy_from_slice(&sum.to_le_bytes());
    assert_eq!(
        World::restore(plan.clone(), &b).unwrap_err(),
        CheckpointError::SceneMismatch
    );
    let (r, _) = World::restore(plan, &image).unwrap();
    assert_eq!(r.state_hash(), w.state_hash());
}

/// A bed settled behind the plug for one orifice is the bed of another: restored for a
/// configuration that differs only in the plugged bottom's orifice, it opens onto the new
/// orifice and runs as that configuration's own bed does; anything else that differs, or
/// an orifice already open, is refused.
#[test]
fn a_bed_behind_the_plug_is_restored_for_another_orifice_and_nothing_else() {
    let config = |orifice: f64, dt: f64| {
        let walls = silo_walls(0.03, orifice, [0.003, 0.0], true, None);
        paper_config(dt, 0.9, 0.5, walls, 9.81, 2.0)
    };
    let parts = gas_in_cylinder(120, 0.8 * PAPER_RADIUS, PAPER_RADIUS, 0.04, 0.5, 5, 0.03);
    let plan = |c| Plan::for_particles(c, &parts).unwrap();
    let (narrow, wide) = (config(0.012, 1.5e-6), config(0.018, 1.5e-6));
    // The wide orifice's own run, and the narrow one's bed branched to it.
    let mut own = World::new(plan(wide.clone()), &parts).unwrap();
    own.run(400).unwrap();
    let mut bed = World::new(plan(narrow.clone()), &parts).unwrap();
    bed.run(400).unwrap();
    assert_eq!(
        bed.state_hash(),
        own.state_hash(),
        "the plug hides the orifice"
    );
    let image = bed.checkpoint(b"state");
    assert!(matches!(
        World::restore(plan(wide.clone()), &image),
        Err(CheckpointError::SceneMismatch)
    ));
    let (mut branched, extra) =
        World::restore_behind_plugs(plan(wide.clone()), &narrow, &image).unwrap();
    assert_eq!(extra, b"state");
    assert_eq!(branched.walls()[1], wide.walls[1]);
    for w in [&mut own, &mut branched] {
        w.set_plugged(false);
        w.run(20_000).unwrap();
    }
    assert_eq!(branched.state_hash(), own.state_hash());
    // The opened narrow run differs: the orifice is felt once the plug is out.
    bed.set_plugged(false);
    bed.run(20_000).unwrap();
    assert_ne!(bed.state_hash(), own.state_hash());
    // A bed of another step, or one already open, is not this configuration's bed.
    let mut other = World::new(plan(config(0.012, 1.4e-6)), &parts).unwrap();
    other.run(10).unwrap();
    assert!(matches!(
        World::restore_behind_plugs(
            plan(wide.clone()),
            &config(0.012, 1.4e-6),
            &other.checkpoint(b"")
        ),
        Err(CheckpointError::SceneMismatch)
    ));
    let open = bed.checkpoint(b"");
    assert!(matches!(
        World::restore_behind_plugs(plan(wide), &narrow, &open),
        Err(CheckpointError::SceneMismatch)
    ));
}

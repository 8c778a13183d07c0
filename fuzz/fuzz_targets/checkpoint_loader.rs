//! The checkpoint loader: arbitrary bytes — and damaged real checkpoints, whose checksum
//! is recomputed so the parser itself is exercised — give an error or a world, never a
//! panic.
#![no_main]

use glam::DVec3;
use libfuzzer_sys::fuzz_target;
use silodem::validate::{floor, paper_config, PAPER_RADIUS};
use silodem_core::checkpoint::checksum;
use silodem_core::{ParticleInit, Plan, World};
use std::sync::OnceLock;

fn reference() -> &'static (Plan, Vec<u8>) {
    static R: OnceLock<(Plan, Vec<u8>)> = OnceLock::new();
    R.get_or_init(|| {
        let parts: Vec<ParticleInit> = (0..4)
            .map(|k| {
                ParticleInit::at_rest(
                    k,
                    PAPER_RADIUS,
                    DVec3::new(0.0, 0.0, 0.003 + 0.006 * k as f64),
                )
            })
            .collect();
        let plan = Plan::for_particles(
            paper_config(1e-6, 0.9, 0.5, vec![floor(Some(1.0))], 9.81, 1.0),
            &parts,
        )
        .unwrap();
        let mut w = World::new(plan.clone(), &parts).unwrap();
        w.run(200).unwrap();
        (plan, w.checkpoint(b"extra"))
    })
}

fuzz_target!(|data: &[u8]| {
    let (plan, good) = reference();
    let _ = World::restore(plan.clone(), data);
    if data.len() >= 3 {
        // Overwrite a few bytes of a valid image and fix its checksum.
        let mut img = good.clone();
        let body = img.len() - 8;
        for chunk in data.chunks(3) {
            if chunk.len() == 3 {
                let at = (u16::from_le_bytes([chunk[0], chunk[1]]) as usize) % body;
                img[at] = chunk[2];
            }
        }
        let sum = checksum(&img[..body]);
        img[body..].copy_from_slice(&sum.to_le_bytes());
        if let Ok((w, _)) = World::restore(plan.clone(), &img) {
            let _ = w.state_hash();
        }
    }
});

//! The scene parser and validator: any text gives a scene or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use silodem::scene::Scene;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(scene) = Scene::parse(text) {
        if scene.particles.csv.is_some() {
            return; // would read a file named by the fuzzer
        }
        let _ = silodem::run::plan_scene(&scene, text);
        let _ = scene.to_toml();
    }
});

//! `particles.distribution`: the sizes of a fill from a discrete (by number or mass),
//! log-normal or sieve distribution. Over 30 000 draws of the insertion's own counters
//! the mass fractions are the requested ones within 0.01; the insertion honours the
//! sizes and the plan's size range follows them; a polydisperse run gives the serial
//! bits on 2 domains and resumed; a distribution that cannot be is refused naming the
//! field, the value, the range and the line, exit status 2.

use common::{advance, domains_and_resume_keep_the_bits, start};
use silodem::rng::counter_uniform;
use silodem::scene::sizes::{SizeDistribution, Sizes};
use silodem::scene::Scene;

mod common;

const DRAWS: u64 = 30_000;

/// The table `[particles.distribution]` given as TOML lines.
fn distribution(lines: &str) -> SizeDistribution {
    toml::from_str(lines).unwrap()
}

/// The diameters the insertion draws for particles 0..DRAWS with seed 1.
fn drawn(sizes: &Sizes) -> Vec<f64> {
    (0..DRAWS)
        .map(|id| sizes.diameter(counter_uniform(1, id, 0)))
        .collect()
}

/// The mass fraction of the draws in each of `bins` ([lo, hi), m).
fn mass_fractions(d: &[f64], bins: &[(f64, f64)]) -> Vec<f64> {
    let total: f64 = d.iter().map(|x| x * x * x).sum();
    bins.iter()
        .map(|&(lo, hi)| {
            let m: f64 = d
                .iter()
                .filter(|&&x| x >= lo && x < hi)
                .map(|x| x * x * x)
                .sum();
            m / total
        })
        .collect()
}

fn assert_close(got: &[f64], want: &[f64], what: &str) {
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= 0.01, "{what}: {got:?} against {want:?}");
    }
}

fn phi(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

#[test]
fn the_draws_have_the_requested_mass_fractions() {
    // Bimodal by mass: half the mass in 4 mm spheres, half in 6 mm.
    let bimodal = distribution(
        "kind = \"discrete\"\ndiameters = [0.004, 0.006]\nfractions = [0.5, 0.5]\nby = \"mass\"\n",
    );
    let d = drawn(&bimodal.sizes().unwrap());
    let got = mass_fractions(&d, &[(0.0, 0.005), (0.005, 1.0)]);
    println!("bimodal by mass: {got:?}");
    assert_close(&got, &[0.5, 0.5], "bimodal by mass");
    // By number: 30 % of the spheres large.
    let by_number =
        distribution("kind = \"discrete\"\ndiameters = [0.004, 0.006]\nfractions = [0.7, 0.3]\n");
    let d = drawn(&by_number.sizes().unwrap());
    let large = d.iter().filter(|&&x| x > 0.005).count() as f64 / DRAWS as f64;
    assert!((large - 0.3).abs() <= 0.01, "{large}");
    // Log-normal by mass, median 5 mm, σ = 0.25, cut to [3, 8] mm: the mass-weighted
    // diameter is log-normal about the median, cut to the same range.
    let lognormal = distribution(
        "kind = \"lognormal\"\nmedian = 0.005\nsigma = 0.25\nmin = 0.003\nmax = 0.008\nby = \"mass\"\n",
    );
    let d = drawn(&lognormal.sizes().unwrap());
    assert!(d.iter().all(|&x| (0.003..=0.008).contains(&x)));
    let edges = [0.003, 0.004, 0.005, 0.006, 0.008];
    let z = |x: f64| (libm::log(x) - libm::log(0.005)) / 0.25;
    let (fa, fb) = (phi(z(0.003)), phi(z(0.008)));
    let want: Vec<f64> = edges
        .windows(2)
        .map(|w| (phi(z(w[1])) - phi(z(w[0]))) / (fb - fa))
        .collect();
    let bins: Vec<(f64, f64)> = edges.windows(2).map(|w| (w[0], w[1])).collect();
    let got = mass_fractions(&d, &bins);
    println!("log-normal by mass: {got:?} against {want:?}");
    assert_close(&got, &want, "log-normal by mass");
    // A sieve analysis: 20 % of the mass between 2 and 3 mm, 50 % between 3 and 4, 30 %
    // between 4 and 5.
    let sieve = distribution(
        "kind = \"sieve\"\ndiameters = [0.002, 0.003, 0.004, 0.005]\npassing = [0.0, 0.2, 0.7, 1.0]\n",
    );
    let d = drawn(&sieve.sizes().unwrap());
    let got = mass_fractions(&d, &[(0.002, 0.003), (0.003, 0.004), (0.004, 0.0050001)]);
    println!("sieve: {got:?}");
    assert_close(&got, &[0.2, 0.5, 0.3], "sieve");
}

/// The tiny preset with its fill drawn from a bimodal distribution by mass (4.6 and
/// 5.8 mm, half the mass each), a 0.3 s discharge.
fn bimodal_tiny(dir: &std::path::Path) -> std::path::PathBuf {
    common::tiny_scene(
        dir,
        &[
            ("duration = 2.0", "duration = 0.3"),
            (
                "diameter = 0.0058",
                "[particles.distribution]\nkind = \"discrete\"\ndiameters = [0.0046, 0.0058]\nfractions = [0.5, 0.5]\nby = \"mass\"",
            ),
        ],
    )
}

#[test]
fn the_fill_and_the_plan_follow_the_distribution_and_runs_keep_the_bits() {
    let dir = common::scratch("sizes", "bimodal");
    let scene = bimodal_tiny(&dir);
    let (parsed, text) = Scene::load(scene.to_str().unwrap()).unwrap();
    assert_eq!(parsed.radius_range().unwrap(), (0.0023, 0.0029));
    let parts = silodem::run::fill::insert_particles(&parsed).unwrap();
    assert_eq!(parts.len(), 360);
    let small = parts.iter().filter(|p| p.radius == 0.0023).count();
    assert_eq!(
        small + parts.iter().filter(|p| p.radius == 0.0029).count(),
        360
    );
    // 0.5 / 4.6³ : 0.5 / 5.8³ by number: 2 / 3 of the spheres small, ± a few sigma.
    assert!((small as f64 / 360.0 - 0.667).abs() < 0.08, "{small}");
    let plan = silodem::run::plan_scene(&parsed, &text).unwrap();
    let described = silodem::run::describe_plan(&parsed, &plan);
    assert!(
        described.contains("radius 2.3000e-3..2.9000e-3 m"),
        "{described}"
    );
    let whole = advance(start(&scene, &dir.join("whole")), None);
    assert!(whole.finished && whole.discharged_count > 20, "{whole:?}");
    domains_and_resume_keep_the_bits(&scene, &dir, &whole, &[2], whole.steps - 2_000);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn distributions_that_cannot_be_are_refused_with_field_value_range_and_line() {
    let dir = common::scratch("sizes", "refused");
    for (table, key, wants) in [
        (
            "kind = \"lognormal\"\nmedian = 0.005\nsigma = 0.0\nmin = 0.003\nmax = 0.008",
            "sigma",
            &["particles.distribution.sigma = 0", "0 < sigma <= 3"][..],
        ),
        (
            "kind = \"sieve\"\ndiameters = [0.002, 0.003, 0.004]\npassing = [0.0, 0.6, 0.5]",
            "passing",
            &[
                "particles.distribution.passing[2] = 0.5",
                "1 at the last sieve",
            ][..],
        ),
        (
            "kind = \"sieve\"\ndiameters = [0.002, 0.004, 0.003]\npassing = [0.0, 0.5, 1.0]",
            "diameters",
            &["particles.distribution.diameters[2] = 0.003", "ascending"][..],
        ),
        (
            "kind = \"discrete\"\ndiameters = [0.004, 0.006]\nfractions = [1.0]",
            "fractions",
            &[
                "particles.distribution.fractions = 1 values",
                "2 values, one per diameter",
            ][..],
        ),
    ] {
        let scene = common::tiny_scene(
            &dir,
            &[(
                "diameter = 0.0058",
                &format!("[particles.distribution]\n{table}"),
            )],
        );
        common::refused_at(&scene, &dir, &format!("{key} ="), wants);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

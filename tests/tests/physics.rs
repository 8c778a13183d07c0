//! Physics validation against analytic results (issue: the kernel's "tests that must pass").
//! Each test runs the same scenario as `silodem validate` and asserts its tolerance.

use silodem::validate::{self, Check};

fn assert_checks(checks: &[Check]) {
    let table = validate::markdown(checks);
    for c in checks {
        assert!(
            c.measured.is_finite(),
            "{} measured non-finite\n{table}",
            c.name
        );
        assert!(c.passed(), "{} outside tolerance\n{table}", c.name);
    }
    // Shown with `-- --nocapture`.
    println!("{table}");
}

#[test]
fn head_on_restitution_and_hertz_contact_time() {
    let checks = validate::collisions();
    assert_eq!(checks.len(), 15);
    assert_checks(&checks);
}

#[test]
fn static_overlap_on_the_bottom() {
    assert_checks(&[validate::static_overlap()]);
}

#[test]
fn sliding_turns_to_rolling_at_five_sevenths() {
    assert_checks(&validate::sliding_to_rolling());
}

#[test]
fn the_linear_law_rebounds_at_e_n_in_its_closed_form_contact_time() {
    assert_checks(&validate::hooke_checks());
}

#[test]
fn each_tangential_spring_sticks_and_oscillates_at_its_closed_form_period_and_decay() {
    assert_checks(&validate::tangential_checks());
}

#[test]
fn rolling_resistance_stops_a_rolling_sphere_where_the_constant_couple_predicts() {
    assert_checks(&validate::rolling_checks());
}

#[test]
fn the_rolling_spring_holds_below_its_angle_rolls_above_and_yields_at_its_limit() {
    assert_checks(&validate::epsd2_checks());
}

#[test]
fn cohesion_holds_until_the_analytic_pull_off_force() {
    assert_checks(&validate::cohesion_checks());
}

#[test]
fn sphere_on_spinning_plate_circles_at_two_sevenths() {
    assert_checks(&validate::spinning_plate());
}

#[test]
fn elastic_frictionless_gas_conserves_energy() {
    assert_checks(&[validate::energy_conservation(100_000)]);
}

#[test]
fn momentum_is_conserved_exactly_in_integers() {
    let (steps, bad) = validate::momentum_conservation(20_000);
    assert_eq!(steps, 20_000);
    assert_eq!(bad, 0, "integer momentum changed on {bad} steps");
}

#[test]
fn sphere_bounces_off_the_orifice_rim() {
    let (got, want) = validate::rim_bounce();
    // It comes back up (no fall-through) and is deflected towards the hole's centre
    // (no phantom horizontal face over the hole, which would send it straight up).
    assert!(got.z > 0.0, "fell through: {got:?}");
    assert!(
        got.x < -0.5,
        "no sideways deflection (phantom face?): {got:?}"
    );
    assert_checks(&validate::rim_checks());
    let _ = want;
}

#[test]
fn a_plug_alone_is_the_orifices_disc_while_plugged_and_nothing_once_open() {
    assert_checks(&validate::plug_checks());
}

#[test]
fn sphere_falls_through_a_wide_orifice_untouched() {
    let (contacts, vz) = validate::falls_through_hole();
    assert_eq!(contacts, 0);
    assert!(vz < 0.0);
}

#[test]
fn hopper_face_rebounds_along_its_normal_and_rolls_at_five_sevenths_g_sin_beta() {
    assert_checks(&validate::hopper_checks());
}

#[test]
fn translating_floors_drag_bounce_and_release_a_sphere_as_their_motion_implies() {
    assert_checks(&validate::moving_wall_checks());
}

#[test]
fn a_tessellated_plane_bounces_and_rolls_a_sphere_as_the_analytic_plane_does() {
    assert_checks(&validate::mesh_checks());
}

#[test]
fn walls_turning_about_their_own_lines_drag_and_strike_as_about_the_silo_axis() {
    assert_checks(&validate::pose_checks());
}

#[test]
fn sphere_across_a_slot_rests_on_both_edges_with_hertz_overlap() {
    assert_checks(&validate::slot_checks());
}

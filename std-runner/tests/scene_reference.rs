//! `docs/scenes.md` documents every field of a scene file, and nothing else.
//!
//! The schema's fields come from the `Scene` types themselves, two ways that check each
//! other:
//!
//! - two scenes with every optional field and table set (one per contact model) are parsed
//!   into `Scene` and serialised to JSON; walking the JSON gives each field's dotted path
//!   (`silo.orifice_offset`, `materials[].density`, `particles.list[].id`);
//! - at every table of that JSON, an unknown key is added and the scene parsed again: serde's
//!   `deny_unknown_fields` error lists every field the struct declares ("expected one of …"),
//!   so a field the two scenes forgot to set (an optional one, skipped when serialised) fails
//!   here instead of going unnoticed.
//!
//! The reference's fields are the first cells of its table rows, written as `` `path` ``.
//! The shorthand wall tables (`[[planes]]`, `[[cones]]`, `[[meshes]]`) hold `[[walls]]`
//! entries without `shape`: their fields are documented as `walls[].…`, and each of their
//! entries sets only its shape's fields (a subset of what the type declares).

use serde_json::Value;
use silodem::scene::Scene;
use std::collections::BTreeSet;

/// Every field set, the effective contact model.
const FULL_EFFECTIVE: &str = r#"
name = "full"
seed = 7
gravity = 9.81

[time]
dt = 2e-5
impact_velocity = 2.0
skin = 0.001

[[materials]]
name = "glass"
density = 2655.0
youngs_modulus = 3e7
poisson_ratio = 0.25

[contact]
model = "effective"
youngs_modulus = 3e7
shear_modulus = 1e6
restitution = 0.9
friction = 0.5
normal = { model = "hooke", stiffness = 2000.0, tangential_ratio = 0.25 }
tangential = { model = "linear", stiffness = 500.0 }
rolling = { model = "cdt", friction = 0.1 }
cohesion = { model = "sjkr", energy_density = 1e4 }

[silo]
radius = 0.03
height = 0.12
orifice_diameter = 0.0174
orifice_offset = [0.005, 0.0]
wall_material = 0
walls = "meshes"
shape = "bin"
width = 0.06
depth = 0.024
periodic_depth = true

[rotation]
frequency = 1.0
ramp_time = 0.1
during_fill = true
axis = [0.0, 0.0, 1.0]
point = [0.0, 0.0, 0.0]

[vibration]
amplitude = 0.0005
frequency = 30.0
direction = [0.0, 0.0, 1.0]
during_fill = true
duration = 1.0

[[planes]]
point = [0.0, 0.0, 0.2]
normal = [0.0, 0.0, -1.0]
material = 0
remove_after = 0.5
rotation = { frequency = 2.0, ramp_time = 0.1, during_fill = true, axis = [1.0, 0.0, 0.0], point = [0.0, 0.0, 0.04] }
vibration = { amplitude = 0.0005, frequency = 30.0, direction = [1.0, 0.0, 0.0], during_fill = true, duration = 1.0 }
translation = { velocity = [0.0, 0.0, 0.01], during_fill = true, duration = 0.5 }

[[cones]]
bottom_height = 0.02
bottom_radius = 0.01
top_height = 0.03
top_radius = 0.0
material = 0
turning = true
remove_after = 0.5
rotation = { frequency = 2.0, ramp_time = 0.1, during_fill = true, axis = [1.0, 0.0, 0.0], point = [0.0, 0.0, 0.04] }
vibration = { amplitude = 0.0005, frequency = 30.0, direction = [1.0, 0.0, 0.0], during_fill = true, duration = 1.0 }
translation = { velocity = [0.0, 0.0, 0.01], during_fill = true, duration = 0.5 }

[[meshes]]
stl = "roof.stl"
scale = 0.001
offset = [0.0, 0.0, 0.001]
material = 0
turning = true
remove_after = 0.5
rotation = { frequency = 2.0, ramp_time = 0.1, during_fill = true, axis = [1.0, 0.0, 0.0], point = [0.0, 0.0, 0.04] }
vibration = { amplitude = 0.0005, frequency = 30.0, direction = [1.0, 0.0, 0.0], during_fill = true, duration = 1.0 }
translation = { velocity = [0.0, 0.0, 0.01], during_fill = true, duration = 0.5 }

[[walls]]
shape = "mesh"
point = [0.0, 0.0, 0.2]
normal = [0.0, 0.0, -1.0]
bottom_height = 0.02
bottom_radius = 0.01
top_height = 0.03
top_radius = 0.0
stl = "roof.stl"
scale = 0.001
offset = [0.0, 0.0, 0.001]
material = 0
turning = true
remove_after = 0.5
rotation = { frequency = 2.0, ramp_time = 0.1, during_fill = true, axis = [1.0, 0.0, 0.0], point = [0.0, 0.0, 0.04] }
vibration = { amplitude = 0.0005, frequency = 30.0, direction = [1.0, 0.0, 0.0], during_fill = true, duration = 1.0 }
translation = { velocity = [0.0, 0.0, 0.01], during_fill = true, duration = 0.5 }

[particles]
count = 10
material = 0
diameter = 0.0058
diameter_min = 0.005
diameter_max = 0.006
csv = "bed.csv"

[particles.distribution]
kind = "lognormal"
diameters = [0.004, 0.006]
fractions = [0.5, 0.5]
by = "mass"
median = 0.005
sigma = 0.25
min = 0.003
max = 0.008
passing = [0.0, 1.0]

[[particles.list]]
id = 1
radius = 0.0029
position = [0.0, 0.0, 0.01]
velocity = [0.0, 0.0, -1.0]
angular_velocity = [0.0, 0.0, 0.0]
material = 0

[fill]
settle_kinetic_energy = 1e-8
max_time = 0.8
check_interval = 0.01
opening_time = 0.4
insert_from = 0.01
region = { shape = "box", centre = [0.0, 0.0], radius = 0.01, min = [-0.01, -0.01], max = [0.01, 0.01], bottom = 0.0, top = 0.1 }

[discharge]
duration = 3.0
removal_depth = 0.02
recycle = true
clog_time = 0.5
stop_at_clog = false
skip_initial = 0.2
min_remaining_fraction = 0.1
until_end = true
permanent_clog_time = 1.0

[[discharge.outlets]]
shape = "box"
height = -0.02
min = [-0.01, -0.01, -0.05]
max = [0.01, 0.01, -0.01]

[output]
sample_interval = 0.01
dump_interval = 0.1
dump_formats = ["csv", "vtu"]
vtk_compression = "zlib"
dump_contacts = true
checkpoint_interval = 0.5
plots = true

[cg]
kernel = "lucy"
width = 0.0029
geometry = "axisymmetric"
grid = [22, 90]
z_min = -0.0087
z_max = 0.12
interval = 0.01
start = 0.2
end = 1.0
flowing_only = true
contact_stress = true
maps = ["phi"]
profile_points = 121
"#;

/// The other contact model: its tables replace the effective constants.
fn full_mixed() -> String {
    let start = FULL_EFFECTIVE.find("[contact]").unwrap();
    let end = FULL_EFFECTIVE.find("[silo]").unwrap();
    format!(
        "{}[contact]\nmodel = \"mixed\"\nrestitution = [[0.9]]\nfriction = [[0.5]]\n\
         normal = {{ model = \"hooke\", stiffness = 2000.0, tangential_ratio = 0.5 }}\n\
         tangential = {{ model = \"mindlin\", stiffness = 400.0 }}\n\
         rolling = {{ model = \"cdt\", friction = [[0.2]] }}\n\
         cohesion = {{ model = \"sjkr\", energy_density = [[2e4]] }}\n\n{}",
        &FULL_EFFECTIVE[..start],
        &FULL_EFFECTIVE[end..]
    )
}

const UNKNOWN: &str = "zz_not_a_field";

/// The fields serde declares for the table at `path` (a chain of object keys, `[]` for the
/// first element of an array), read from the error of a scene with an unknown key there.
fn declared_fields(scene: &Value, path: &[String]) -> BTreeSet<String> {
    let mut probe = scene.clone();
    let mut node = &mut probe;
    for step in path {
        node = if step == "[]" {
            &mut node.as_array_mut().expect("an array")[0]
        } else {
            node.get_mut(step).expect("a key")
        };
    }
    node.as_object_mut()
        .expect("a table")
        .insert(UNKNOWN.into(), Value::from(1));
    let err = serde_json::from_value::<Scene>(probe)
        .expect_err("an unknown field is refused")
        .to_string();
    assert!(
        err.contains(&format!("unknown field `{UNKNOWN}`")),
        "at {path:?}: {err}"
    );
    let expected = err.split_once("expected").map_or("", |(_, rest)| rest);
    expected
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// The dotted field paths of `node`, checked table by table against what serde declares.
fn walk(root: &Value, node: &Value, path: &mut Vec<String>, out: &mut BTreeSet<String>) {
    let Value::Object(map) = node else { return };
    let mut declared = declared_fields(root, path);
    // The contact table is an enum tagged by `model`: serde takes the tag before the
    // variant's fields, so the tag is not among the fields its error lists.
    if path.len() == 1 && path[0] == "contact" {
        declared.insert("model".into());
    }
    let present: BTreeSet<String> = map.keys().cloned().collect();
    if shorthand(path) {
        assert!(
            present.is_subset(&declared),
            "the table at {} sets fields its type does not declare",
            dotted(path, "")
        );
    } else {
        assert_eq!(
            present,
            declared,
            "the full scenes of this test must set every field of the table at {}",
            dotted(path, "")
        );
    }
    for (key, value) in map {
        out.insert(dotted(&as_walls(path), key));
        path.push(key.clone());
        match value {
            Value::Object(_) => walk(root, value, path, out),
            Value::Array(items) if items.first().is_some_and(Value::is_object) => {
                path.push("[]".into());
                walk(root, &items[0], path, out);
                path.pop();
            }
            _ => {}
        }
        path.pop();
    }
}

/// Whether `path` is an entry of a shorthand wall table (or a table inside one).
fn shorthand(path: &[String]) -> bool {
    path.first()
        .is_some_and(|t| ["planes", "cones", "meshes"].contains(&t.as_str()))
        && path.get(1).is_some_and(|s| s == "[]")
        && path.len() == 2
}

/// `path` with a shorthand wall table named `walls`, the table its fields are documented
/// under.
fn as_walls(path: &[String]) -> Vec<String> {
    let mut p = path.to_vec();
    if p.first()
        .is_some_and(|t| ["planes", "cones", "meshes"].contains(&t.as_str()))
    {
        p[0] = "walls".into();
    }
    p
}

fn dotted(path: &[String], key: &str) -> String {
    let mut s = String::new();
    for step in path {
        if step == "[]" {
            s.push_str("[]");
        } else {
            if !s.is_empty() {
                s.push('.');
            }
            s.push_str(step);
        }
    }
    if !key.is_empty() {
        if !s.is_empty() {
            s.push('.');
        }
        s.push_str(key);
    }
    s
}

/// Every field of the scene schema, as dotted paths.
fn schema_fields() -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for text in [FULL_EFFECTIVE.to_string(), full_mixed()] {
        let scene = Scene::parse(&text).unwrap_or_else(|e| panic!("full scene: {e}"));
        let value = serde_json::to_value(&scene).unwrap();
        walk(&value, &value, &mut Vec::new(), &mut out);
    }
    out
}

/// The fields a reference documents: the first cell of every table row, if it is one
/// backticked path.
fn documented_fields(markdown: &str) -> BTreeSet<String> {
    markdown
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|rest| rest.split_once("` |"))
        .map(|(field, _)| field.to_string())
        .collect()
}

/// What is wrong with a reference that documents `documented` for `schema`.
fn coverage_errors(schema: &BTreeSet<String>, documented: &BTreeSet<String>) -> Vec<String> {
    let mut errors: Vec<String> = schema
        .difference(documented)
        .map(|f| format!("`{f}` is a scene field but docs/scenes.md has no row for it"))
        .collect();
    errors.extend(
        documented
            .difference(schema)
            .map(|f| format!("docs/scenes.md has a row for `{f}`, which is no scene field")),
    );
    errors
}

#[test]
fn the_schema_is_read_from_the_scene_types() {
    let fields = schema_fields();
    for f in [
        "name",
        "time.dt",
        "materials[].density",
        "contact.model",
        "contact.shear_modulus",
        "contact.restitution",
        "silo.orifice_offset",
        "walls[].normal",
        "walls[].shape",
        "particles.list[].angular_velocity",
        "discharge.permanent_clog_time",
        "cg.profile_points",
    ] {
        assert!(fields.contains(f), "{f} missing from {fields:?}");
    }
    assert!(!fields.iter().any(|f| f.contains(UNKNOWN)));
}

#[test]
fn a_table_the_full_scenes_leave_out_is_found() {
    // Without `[cg]` (an optional table) the walk still passes, but the top-level table's
    // declared fields include `cg`, which the scene then lacks.
    let start = FULL_EFFECTIVE.find("[cg]").unwrap();
    let scene = Scene::parse(&FULL_EFFECTIVE[..start]).unwrap();
    let value = serde_json::to_value(&scene).unwrap();
    let outcome = std::panic::catch_unwind(|| {
        walk(&value, &value, &mut Vec::new(), &mut BTreeSet::new());
    });
    assert!(
        outcome.is_err(),
        "a scene without [cg] was taken as complete"
    );
}

#[test]
fn coverage_errors_name_missing_and_unknown_fields() {
    let schema: BTreeSet<String> = ["silo.radius", "silo.height"].map(String::from).into();
    let doc = documented_fields("| `silo.radius` | m |\n| `silo.hieght` | m |\n| other | x |\n");
    let errors = coverage_errors(&schema, &doc);
    assert_eq!(errors.len(), 2, "{errors:?}");
    assert!(errors[0].contains("`silo.height` is a scene field"));
    assert!(errors[1].contains("`silo.hieght`, which is no scene field"));
}

#[test]
fn docs_scenes_md_documents_every_scene_field_and_no_other() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/scenes.md");
    let markdown = std::fs::read_to_string(path).expect("docs/scenes.md exists");
    let errors = coverage_errors(&schema_fields(), &documented_fields(&markdown));
    assert!(errors.is_empty(), "{}", errors.join("\n"));
}

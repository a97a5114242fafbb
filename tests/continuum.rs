//! What the messages say when equilibria are not isolated: the free coordinate and the fix
//! that fits it (a free position wants `ignorable = true` or a stiffness, a free velocity wants
//! damping), for a model written here by hand.

use slosh_model::continuum::advice;
use slosh_model::{CoordinateInfo, ModelInfo};

static COORDINATES: [CoordinateInfo; 2] = [
    CoordinateInfo {
        name: "x",
        doc: "a cart with no spring",
        unit: "m",
        ignorable: false,
    },
    CoordinateInfo {
        name: "y",
        doc: "a cyclic coordinate",
        unit: "m",
        ignorable: true,
    },
];

static STATES: [&str; 3] = ["x", "x_dot", "y_dot"];

static INFO: ModelInfo = ModelInfo {
    name: "toy",
    spec: "toy",
    spec_file: "toy.toml",
    variant: "",
    base: "toy",
    doc: "",
    coordinates: &COORDINATES,
    parameters: &[],
    derived: &[],
    state_names: &STATES,
    equations: "",
    equations_latex: "",
    equations_json: "",
    spec_text: "",
    source: "",
};

#[test]
fn a_free_position_is_told_to_be_ignorable_or_stiff() {
    let text = advice(&INFO, &[vec![1.0, 0.0, 0.0]]);
    assert!(text.contains("the position of `x` is free"), "{text}");
    assert!(text.contains("`ignorable = true`"), "{text}");
    assert!(!text.contains("velocity"), "{text}");
}

#[test]
fn a_free_velocity_is_told_to_be_damped() {
    let text = advice(&INFO, &[vec![0.0, 0.0, 1.0]]);
    assert!(text.contains("the velocity of `y` is free"), "{text}");
    assert!(text.contains("damp it"), "{text}");
    assert!(!text.contains("position"), "{text}");
}

#[test]
fn both_are_named_when_the_null_space_holds_both() {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let text = advice(&INFO, &[vec![s, 0.0, s]]);
    assert!(
        text.contains("position of `x`") && text.contains("velocity of `y`"),
        "{text}"
    );
    let text = advice(&INFO, &[vec![0.0, 1.0, 0.0], vec![0.0, 0.0, 1.0]]);
    assert!(
        text.contains("the velocities of `x` and `y` are free"),
        "{text}"
    );
}

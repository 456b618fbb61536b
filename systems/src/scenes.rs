//! The scenes of `scenes/` that the program carries: the default run, the benchmark and
//! the validation cases.

/// A scene of `scenes/`, built into the program.
macro_rules! builtin {
    ($file:literal) => {
        (
            concat!("scenes/", $file),
            include_str!(concat!("../../scenes/", $file)),
        )
    };
}

/// The scene that `swesph` runs when called with no arguments.
pub const DEFAULT_SCENE: (&str, &str) = builtin!("dam_break_dry_1d.ron");

/// Stoker's dam break, for the validation table.
pub const WET_DAM_BREAK: (&str, &str) = builtin!("dam_break_wet_1d.ron");

/// The scene that `swesph bench` scales, and the radial case of the validation table.
pub const BENCH_SCENE: (&str, &str) = builtin!("radial_dam_break.ron");

/// The bed cases of the validation table.
pub const LAKE_IMMERSED: (&str, &str) = builtin!("lake_at_rest_immersed_bump.ron");
/// The lake at rest over an emerged bump.
pub const LAKE_EMERGED: (&str, &str) = builtin!("lake_at_rest_emerged_bump.ron");
/// Coriolis's inertial circle of a free patch.
pub const INERTIAL_CIRCLE: (&str, &str) = builtin!("inertial_circle.ron");
/// Rossby's adjustment of a step in the surface under Coriolis.
pub const ROSSBY: (&str, &str) = builtin!("rossby_adjustment.ron");
/// Wind set-up in a closed 1-D basin.
pub const WIND_SETUP: (&str, &str) = builtin!("wind_setup_1d.ron");
/// The inverse barometer in a closed 1-D basin.
pub const INVERSE_BAROMETER: (&str, &str) = builtin!("inverse_barometer_1d.ron");
/// Proudman's forced rise under a moving low.
pub const PROUDMAN: (&str, &str) = builtin!("proudman_1d.ron");
/// A damping zone taking in a solitary wave.
pub const DAMPING_ZONE: (&str, &str) = builtin!("damping_zone_1d.ron");
/// Sampson's damped oscillation in a parabolic bowl (LinearFriction).
pub const SAMPSON_1D: (&str, &str) = builtin!("sampson_1d.ron");
/// Thacker's oscillation in 1-D, on a steep bowl.
pub const THACKER_1D: (&str, &str) = builtin!("thacker_1d.ron");
/// Thacker's oscillation in 1-D, on a mild bowl.
pub const THACKER_1D_MILD: (&str, &str) = builtin!("thacker_1d_mild.ron");
/// Thacker's oscillation in 2-D.
pub const THACKER_2D: (&str, &str) = builtin!("thacker_2d.ron");
/// Normal flow down a slope with Manning friction.
pub const NORMAL_FLOW: (&str, &str) = builtin!("normal_flow_slope.ron");

/// The moving-wall case of the validation table.
pub const PISTON: (&str, &str) = builtin!("piston_bore_1d.ron");

/// The solitary wave on a plane beach (NTHMP BP4), non-breaking and breaking.
pub const SOLITARY_BEACH: (&str, &str) = builtin!("solitary_wave_beach.ron");
/// The breaking solitary wave (H/d = 0.3).
pub const SOLITARY_BEACH_BREAKING: (&str, &str) = builtin!("solitary_wave_beach_breaking.ron");

//! The scenario file's tables as they are read (serde), before validation ([`super::Scenario`]).

use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ScenarioFile {
    pub(super) name: Option<String>,
    #[allow(dead_code)] // documentation for people reading the file
    pub(super) description: Option<String>,
    pub(super) map: MapSpec,
    pub(super) start: StateSpec,
    pub(super) goal: StateSpec,
    #[serde(default)]
    pub(super) body: Vec<CircleBody>,
    #[serde(default)]
    pub(super) planner: PlannerSpec,
    #[serde(default)]
    pub(super) targets: Vec<TargetSpec>,
    #[serde(default)]
    pub(super) dynamic_model: DynamicSpec,
    pub(super) vessel: Option<VesselSpec>,
    #[serde(default)]
    pub(super) mission: MissionSpec,
    #[serde(default)]
    pub(super) waypoints: Vec<[f64; 2]>,
    /// The route's waypoints as `[latitude, longitude]`, degrees (with `map.datum_deg`).
    #[serde(default)]
    pub(super) waypoints_deg: Vec<[f64; 2]>,
    #[serde(default)]
    pub(super) fairways: Vec<FairwaySpec>,
}

/// A `[[fairways]]` table: a narrow channel, a traffic lane or a separation zone.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FairwaySpec {
    pub(super) name: Option<String>,
    pub(super) kind: String,
    pub(super) width_m: f64,
    #[serde(default)]
    pub(super) centreline_m: Vec<[f64; 2]>,
    /// `[latitude, longitude]`, degrees (with `map.datum_deg`).
    #[serde(default)]
    pub(super) centreline_deg: Vec<[f64; 2]>,
}

/// How a closed-loop mission on this scenario flies (read by `sim`; every field optional, a
/// command-line option overrides it).
///
/// ```toml
/// [mission]
/// horizon_s = 120.0        # the longest look-ahead; beyond it an intermediate goal on the route
/// interval_s = 3.0         # time per plan interval
/// goal_tolerance_m = 20.0  # the goal is reached within this distance
/// tracking_margin_m = 1.0  # a hull model plans every R this much larger
/// length_m = 8.0           # the own hull (the perfect tracker's; a hull model has its own)
/// width_m = 3.0
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionSpec {
    /// Longest look-ahead, seconds.
    pub horizon_s: Option<f64>,
    /// Time per plan interval, seconds.
    pub interval_s: Option<f64>,
    /// Goal tolerance, metres.
    pub goal_tolerance_m: Option<f64>,
    /// With a hull model, how much larger every target's R is planned, metres (the hull's
    /// tracking error; `sim::mission::MissionSettings::tracking_margin_m`).
    pub tracking_margin_m: Option<f64>,
    /// The own hull's length, metres (for the perfect tracker's collision test and goal
    /// tolerance; a hull model has its own).
    pub length_m: Option<f64>,
    /// The own hull's width, metres.
    pub width_m: Option<f64>,
}

/// The own vessel's limits (`planning::vessel::VesselLimits`); unset fields keep its defaults.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct VesselSpec {
    pub(super) max_speed_mps: f64,
    pub(super) cruise_speed_mps: Option<f64>,
    pub(super) min_speed_mps: Option<f64>,
    pub(super) max_accel_mps2: Option<f64>,
    pub(super) max_yaw_rate_dps: Option<f64>,
    pub(super) min_turn_radius_m: Option<f64>,
    pub(super) speed_sigma_mps: Option<f64>,
    pub(super) accel_sigma_mps2: Option<f64>,
    pub(super) yaw_rate_sigma_dps: Option<f64>,
    pub(super) margin: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TargetSpec {
    pub(super) x_m: Option<f64>,
    pub(super) y_m: Option<f64>,
    pub(super) lat_deg: Option<f64>,
    pub(super) lon_deg: Option<f64>,
    pub(super) speed_mps: f64,
    /// Degrees clockwise from north.
    pub(super) course_deg: f64,
    pub(super) length_m: Option<f64>,
    pub(super) width_m: Option<f64>,
    pub(super) ais_a_m: Option<f64>,
    pub(super) ais_b_m: Option<f64>,
    pub(super) ais_c_m: Option<f64>,
    pub(super) ais_d_m: Option<f64>,
    /// How it moves in a simulation beyond its state at the start (`crate::behaviour`).
    #[serde(default)]
    pub(super) changes: Vec<crate::behaviour::CourseChange>,
    #[serde(default)]
    pub(super) route_m: Vec<[f64; 2]>,
    #[serde(default)]
    pub(super) route_deg: Vec<[f64; 2]>,
    pub(super) reaction: Option<crate::behaviour::Reaction>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct DynamicSpec {
    pub(super) zeta: Option<f64>,
    pub(super) eta: Option<f64>,
    pub(super) a: Option<f64>,
    pub(super) b: Option<f64>,
    pub(super) normalization: Option<String>,
    pub(super) prediction: Option<String>,
    pub(super) growth_mps: Option<f64>,
    pub(super) stretch_with_prediction: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MapSpec {
    pub(super) width_m: Option<f64>,
    pub(super) height_m: Option<f64>,
    pub(super) cell_m: f64,
    #[serde(default)]
    pub(super) origin_x_m: f64,
    #[serde(default)]
    pub(super) origin_y_m: f64,
    pub(super) image: Option<String>,
    /// A GeoJSON file of land polygons in WGS84 longitude/latitude (with `datum_deg`).
    pub(super) geojson: Option<String>,
    /// `[latitude, longitude]` of the local frame's origin (x east, y north), degrees.
    pub(super) datum_deg: Option<[f64; 2]>,
    pub(super) dark_below: Option<u8>,
    #[serde(default)]
    pub(super) circles: Vec<CircleShape>,
    #[serde(default)]
    pub(super) rectangles: Vec<RectangleShape>,
    #[serde(default)]
    pub(super) polygons: Vec<PolygonShape>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CircleShape {
    pub(super) x_m: f64,
    pub(super) y_m: f64,
    pub(super) radius_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RectangleShape {
    pub(super) x_min_m: f64,
    pub(super) x_max_m: f64,
    pub(super) y_min_m: f64,
    pub(super) y_max_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PolygonShape {
    pub(super) points_m: Vec<[f64; 2]>,
    /// Rings cut out of the polygon (filled by the even-odd rule with its outline).
    #[serde(default)]
    pub(super) holes_m: Vec<Vec<[f64; 2]>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct StateSpec {
    pub(super) x_m: Option<f64>,
    pub(super) y_m: Option<f64>,
    pub(super) lat_deg: Option<f64>,
    pub(super) lon_deg: Option<f64>,
    pub(super) vx_mps: Option<f64>,
    pub(super) vy_mps: Option<f64>,
    pub(super) speed_mps: Option<f64>,
    /// Degrees clockwise from north.
    pub(super) course_deg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CircleBody {
    #[serde(default)]
    pub(super) forward_m: f64,
    #[serde(default)]
    pub(super) left_m: f64,
    pub(super) radius_m: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PlannerSpec {
    pub(super) total_time_s: Option<f64>,
    pub(super) intervals: Option<usize>,
    pub(super) interpolation_points: Option<usize>,
    pub(super) qc: Option<f64>,
    pub(super) boundary_sigma: Option<f64>,
    pub(super) obstacle_sigma: Option<f64>,
    pub(super) safety_distance_m: Option<f64>,
    pub(super) dense_points_per_interval: Option<usize>,
    pub(super) lm_lambda_initial: Option<f64>,
    pub(super) lm_relative_error_tol: Option<f64>,
    pub(super) lm_max_iterations: Option<usize>,
    pub(super) dynamic_sigma: Option<f64>,
    pub(super) multi_start: Option<bool>,
    pub(super) free_arrival: Option<bool>,
}

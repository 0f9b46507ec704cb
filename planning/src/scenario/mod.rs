//! Scenario files (TOML): the map (an image relative to the file, or shapes), start, goal, hull and
//! planner settings. Every field carries its unit in its name; unknown fields are errors, and every
//! error names the field.
//!
//! ```toml
//! name = "island"
//! waypoints = [[50.0, 35.0]]  # optional: the route between start and goal, metres
//! [map]
//! width_m = 100.0        # with cell_m: 100 columns
//! height_m = 100.0
//! cell_m = 1.0
//! circles = [{ x_m = 50.0, y_m = 50.0, radius_m = 10.0 }]
//! [start]
//! x_m = 20.0
//! y_m = 50.0
//! [goal]
//! x_m = 80.0
//! y_m = 52.0
//! [planner]
//! total_time_s = 10.0
//! safety_distance_m = 2.0
//! [vessel]               # optional: the hull's limits as factors in the plan
//! max_speed_mps = 8.0
//! max_accel_mps2 = 1.0
//! max_yaw_rate_dps = 10.0
//! ```
//!
//! On a chart with a datum, positions may be latitudes and longitudes (projected on the exact
//! tangent plane at the datum, [`crate::geodesy`]) and velocities course and speed:
//!
//! ```toml
//! waypoints_deg = [[59.650, 10.615]]   # [latitude, longitude]
//! [map]
//! image = "../../data/charts/drobak_narrows.png"
//! cell_m = 10.0
//! origin_x_m = -3000.0
//! origin_y_m = -4000.0
//! datum_deg = [59.665, 10.62]          # the local frame's origin: x east, y north
//! [start]
//! lat_deg = 59.631
//! lon_deg = 10.625
//! speed_mps = 5.0
//! course_deg = 0.0                     # clockwise from north
//! [goal]
//! lat_deg = 59.698
//! lon_deg = 10.624
//! ```
//!
//! Fairways ([`crate::fairway`]) are strips about a centreline, in metres or in degrees:
//!
//! ```toml
//! [[fairways]]
//! name = "Drøbaksundet"
//! kind = "narrow_channel"              # or traffic_lane (one way, along the centreline), separation_zone
//! width_m = 500.0
//! centreline_m = [[0.0, -3000.0], [100.0, 3000.0]]   # or centreline_deg = [[lat, lon], ...]
//! ```

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use nalgebra::Vector2;

use crate::behaviour::TargetBehaviour;
use crate::dynamic::{Normalization, Prediction};
use crate::fairway::Fairway;
use crate::geodesy::LocalFrame;
use crate::map::OccupancyGrid;
use crate::planner::{PlannerSettings, Problem};
use crate::sdf::SignedDistanceField;
use crate::{Error, ranges};

mod behaviour;
mod build;
mod land;
mod place;
mod spec;

use build::{check_mission, fairways, ship_body, state, targets, waypoints};
use place::Places;
pub use spec::MissionSpec;
use spec::{MapSpec, ScenarioFile};

/// A loaded, validated scenario: the map, its SDF, the problem and the planner settings.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The scenario's name (the file stem if none is given).
    pub name: String,
    /// The map.
    pub grid: OccupancyGrid,
    /// The problem (its SDF built from the map).
    pub problem: Problem,
    /// The planner settings (defaults where the file is silent).
    pub settings: PlannerSettings,
    /// Time to build the SDF, ms.
    pub sdf_ms: f64,
    /// The `[mission]` table (all unset when the file has none).
    pub mission: MissionSpec,
    /// The route's waypoints between the start and the goal (`waypoints = [[x, y], ...]`, metres;
    /// empty when the file has none): `plan` starts along them
    /// ([`Planner::plan_along`](crate::planner::Planner::plan_along)) and a mission follows them.
    pub waypoints: Vec<Vector2<f64>>,
    /// The map's datum (`map.datum_deg`): where latitudes and longitudes are projected, and how a
    /// position in metres is told as one (`None` when the file gives none).
    pub datum: Option<LocalFrame>,
    /// Narrow channels, traffic lanes and separation zones (`[[fairways]]`; rules 9 and 10, which
    /// D-GPMP2-COLREGs plans by and its checker judges).
    pub fairways: Vec<Fairway>,
    /// How each target moves in a simulation beyond its state at the start, one per
    /// `problem.targets` ([`crate::behaviour`]: course changes, a route, its own action for us).
    pub target_behaviours: Vec<TargetBehaviour>,
}

fn cells(field: &str, length_m: f64, cell: f64) -> Result<usize, Error> {
    let (lo, hi) = ranges::COORDINATE_M;
    let length_m = ranges::check(field, length_m, (cell, hi - lo), "m")?;
    let n = (length_m / cell).round();
    if n > ranges::MAX_MAP_CELLS as f64 {
        return Err(Error::invalid(
            field,
            format!("{length_m} m is {n} cells of {cell} m: more than the limit of {} cells", ranges::MAX_MAP_CELLS),
        ));
    }
    if (n * cell - length_m).abs() > 1e-6 * length_m.max(1.0) {
        return Err(Error::invalid(field, format!("{length_m} m is not a whole number of {cell} m cells")));
    }
    Ok(n as usize)
}

impl Scenario {
    /// Reads and validates a scenario file; a map image is read relative to the file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, Error> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::Io { path: path.display().to_string(), message: e.to_string() })?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        Scenario::from_toml(&text, &base, &stem).map_err(|e| match e {
            Error::Parse { message, .. } => Error::Parse { path: path.display().to_string(), message },
            other => other,
        })
    }

    /// Parses and validates scenario text; `base` is where a map image is looked up.
    pub fn from_toml(text: &str, base: &Path, default_name: &str) -> Result<Scenario, Error> {
        let f: ScenarioFile =
            toml::from_str(text).map_err(|e| Error::Parse { path: "<scenario>".into(), message: e.to_string() })?;
        let m = &f.map;
        let places = Places::new(m.datum_deg)?;
        let grid = map_grid(m, base, places.frame.as_ref())?;
        let t = Instant::now();
        let sdf = Arc::new(SignedDistanceField::from_grid(&grid));
        let sdf_ms = t.elapsed().as_secs_f64() * 1e3;

        let start = places.position("start", (f.start.x_m, f.start.y_m), (f.start.lat_deg, f.start.lon_deg))?;
        let goal = places.position("goal", (f.goal.x_m, f.goal.y_m), (f.goal.lat_deg, f.goal.lon_deg))?;

        let settings = planner_settings(&f, (goal - start).norm())?;

        let body = ship_body(&f)?;
        let start = state(&sdf, "start", start, &f.start)?;
        let goal = state(&sdf, "goal", goal, &f.goal)?;
        let waypoints = waypoints(&f, &places, &sdf)?;
        let (targets, target_behaviours) = targets(&f, &places)?;
        let fairways = fairways(&f, &places)?;
        let problem = Problem { sdf, body, start, goal, targets };
        problem.validate(&settings.dynamic)?;
        let ms = f.mission;
        check_mission(&ms)?;
        Ok(Scenario {
            name: f.name.clone().unwrap_or_else(|| default_name.to_string()),
            grid,
            problem,
            settings,
            sdf_ms,
            mission: ms,
            waypoints,
            datum: places.frame,
            fairways,
            target_behaviours,
        })
    }
}

/// The planner's settings from the `[planner]`, `[dynamic_model]` and `[vessel]` tables (defaults
/// where they are silent), checked; `route_m` is the straight line from start to goal, which a
/// cruise speed turns into the plan's time.
fn planner_settings(f: &ScenarioFile, route_m: f64) -> Result<PlannerSettings, Error> {
    let mut settings = PlannerSettings::default();
    let p = &f.planner;
    settings.total_time_s = p.total_time_s.unwrap_or(settings.total_time_s);
    settings.intervals = p.intervals.unwrap_or(settings.intervals);
    settings.interpolation_points = p.interpolation_points.unwrap_or(settings.interpolation_points);
    settings.qc = p.qc.unwrap_or(settings.qc);
    settings.boundary_sigma = p.boundary_sigma.unwrap_or(settings.boundary_sigma);
    settings.obstacle_sigma = p.obstacle_sigma.unwrap_or(settings.obstacle_sigma);
    settings.safety_distance_m = p.safety_distance_m.unwrap_or(settings.safety_distance_m);
    settings.dense_points_per_interval = p.dense_points_per_interval.unwrap_or(settings.dense_points_per_interval);
    settings.lm.lambda_initial = p.lm_lambda_initial.unwrap_or(settings.lm.lambda_initial);
    settings.lm.common.relative_error_tol = p.lm_relative_error_tol.unwrap_or(settings.lm.common.relative_error_tol);
    settings.lm.common.max_iterations = p.lm_max_iterations.unwrap_or(settings.lm.common.max_iterations);
    settings.dynamic_sigma = p.dynamic_sigma.unwrap_or(settings.dynamic_sigma);
    settings.multi_start = p.multi_start.unwrap_or(settings.multi_start);
    settings.free_arrival = p.free_arrival.unwrap_or(settings.free_arrival);
    let dm = &f.dynamic_model;
    let d = &mut settings.dynamic;
    d.zeta = dm.zeta.unwrap_or(d.zeta);
    d.eta = dm.eta.unwrap_or(d.eta);
    d.a = dm.a.unwrap_or(d.a);
    d.b = dm.b.unwrap_or(d.b);
    d.stretch_with_prediction = dm.stretch_with_prediction.unwrap_or(d.stretch_with_prediction);
    d.normalization = match dm.normalization.as_deref() {
        None | Some("unit_peak") => Normalization::UnitPeak,
        Some("density") => Normalization::Density,
        Some(other) => {
            return Err(Error::invalid(
                "dynamic_model.normalization",
                format!("'{other}' is not one of unit_peak, density"),
            ));
        }
    };
    d.prediction = match dm.prediction.as_deref() {
        Some("frozen") => {
            if dm.growth_mps.is_some() {
                return Err(Error::invalid(
                    "dynamic_model.growth_mps",
                    "only applies to prediction = \"constant_velocity\"",
                ));
            }
            Prediction::Frozen
        }
        None | Some("constant_velocity") => Prediction::ConstantVelocity { growth_mps: dm.growth_mps.unwrap_or(0.0) },
        Some(other) => {
            return Err(Error::invalid(
                "dynamic_model.prediction",
                format!("'{other}' is not one of frozen, constant_velocity"),
            ));
        }
    };
    if let Some(v) = &f.vessel {
        let d = crate::vessel::VesselLimits::default();
        if let Some(cruise) = v.cruise_speed_mps {
            ranges::check("vessel.cruise_speed_mps", cruise, (0.01, v.max_speed_mps), "m/s")?;
            if p.total_time_s.is_some() {
                return Err(Error::invalid(
                    "vessel.cruise_speed_mps",
                    "give either it (the plan then takes the route at that speed) or planner.total_time_s",
                ));
            }
            settings.total_time_s = route_m / cruise;
        }
        settings.vessel = Some(crate::vessel::VesselLimits {
            max_speed_mps: v.max_speed_mps,
            min_speed_mps: v.min_speed_mps.unwrap_or(d.min_speed_mps),
            max_accel_mps2: v.max_accel_mps2.unwrap_or(d.max_accel_mps2),
            max_yaw_rate_dps: v.max_yaw_rate_dps.unwrap_or(d.max_yaw_rate_dps),
            min_turn_radius_m: v.min_turn_radius_m.unwrap_or(d.min_turn_radius_m),
            speed_sigma_mps: v.speed_sigma_mps.unwrap_or(d.speed_sigma_mps),
            accel_sigma_mps2: v.accel_sigma_mps2.unwrap_or(d.accel_sigma_mps2),
            yaw_rate_sigma_dps: v.yaw_rate_sigma_dps.unwrap_or(d.yaw_rate_sigma_dps),
            margin: v.margin.unwrap_or(d.margin),
        });
    }
    settings.validate()?;
    Ok(settings)
}

/// The map's occupancy grid: its image (relative to `base`) or its shapes and GeoJSON land
/// (projected at the datum `frame`).
fn map_grid(m: &MapSpec, base: &Path, frame: Option<&LocalFrame>) -> Result<OccupancyGrid, Error> {
    let cell = ranges::check("map.cell_m", m.cell_m, ranges::CELL_M, "m")?;
    let coordinate = |field: &str, v: f64| ranges::check(field, v, ranges::COORDINATE_M, "m");
    let origin = Vector2::new(coordinate("map.origin_x_m", m.origin_x_m)?, coordinate("map.origin_y_m", m.origin_y_m)?);
    let shapes = land::shapes(m, base, frame)?;
    let grid = match &m.image {
        Some(img) => {
            if !shapes.is_empty() {
                return Err(Error::invalid("map.image", "give either an image or shapes and GeoJSON land, not both"));
            }
            let g = OccupancyGrid::from_image(&base.join(img), origin, cell, m.dark_below.unwrap_or(128))?;
            for (field, given, n) in [("map.width_m", m.width_m, g.cols()), ("map.height_m", m.height_m, g.rows())] {
                if let Some(w) = given
                    && cells(field, w, cell)? != n
                {
                    return Err(Error::invalid(
                        field,
                        format!("{w} m does not match the image's {n} pixels of {cell} m"),
                    ));
                }
            }
            g
        }
        None => {
            let w = m.width_m.ok_or_else(|| Error::invalid("map.width_m", "missing (needed without an image)"))?;
            let h = m.height_m.ok_or_else(|| Error::invalid("map.height_m", "missing (needed without an image)"))?;
            let cols = cells("map.width_m", w, cell)?;
            let rows = cells("map.height_m", h, cell)?;
            OccupancyGrid::from_shapes(origin, cell, rows, cols, &shapes)?
        }
    };
    Ok(grid)
}

/// The scenario files of a folder, sorted.
pub fn scenario_files(dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let rd =
        std::fs::read_dir(dir).map_err(|e| Error::Io { path: dir.display().to_string(), message: e.to_string() })?;
    let mut v: Vec<PathBuf> =
        rd.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "toml")).collect();
    v.sort();
    Ok(v)
}

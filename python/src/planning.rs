//! Scenarios, one-shot plans (D-GPMP2 and D-GPMP2-COLREGs), the COLREG checker on any trajectory,
//! closed-loop missions and AIS decoding: what `dgpmp2 plan`, `sim` and `ais` do, returned as
//! dicts with the command line's JSON keys and numpy arrays for the trajectories.

use std::path::Path;

use colregs::checker::{CheckerParams, check};
use colregs::planner::ColregSettings;
use planning::dynamic::Target;
use planning::scenario::Scenario;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;
use sim::mission::OwnModel;
use sim::scenario::{MissionOptions, apply_interval, fly_scenario, json, plan_scenario};

use crate::convert::{MatIn, mat_out, matrix, vec_out};
use crate::error::bad;

fn sim_err(e: sim::Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn planning_err(e: planning::Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A JSON value as the Python object of the same shape.
pub fn to_python<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            PyList::new(py, items.iter().map(|x| to_python(py, x)).collect::<PyResult<Vec<_>>>()?)?.into_any()
        }
        Value::Object(map) => {
            let d = PyDict::new(py);
            for (k, x) in map {
                d.set_item(k, to_python(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A Python dict (of dicts, lists, strings, numbers and booleans) as a TOML value.
fn to_toml(what: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let k: String = k.extract().map_err(|_| PyTypeError::new_err(format!("{what}: keys are strings")))?;
            let x = to_toml(&format!("{what}.{k}"), &x)?;
            t.insert(k, x);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<pyo3::types::PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(toml::Value::Float(x));
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(toml::Value::String(s));
    }
    if let Ok(items) = v.try_iter() {
        let items: PyResult<Vec<toml::Value>> =
            items.enumerate().map(|(i, x)| to_toml(&format!("{what}[{i}]"), &x?)).collect();
        return Ok(toml::Value::Array(items?));
    }
    Err(PyTypeError::new_err(format!("{what}: a {} is not a TOML value", v.get_type().name()?)))
}

/// A scenario: a map, a start and a goal, the planner's settings, targets (the TOML files of
/// `scenarios/`).
///
/// >>> from dgpmp2.planning import Scenario
/// >>> s = Scenario.from_dict({"map": {"width_m": 300.0, "height_m": 100.0, "cell_m": 1.0},
/// ...     "start": {"x_m": 20.0, "y_m": 50.0}, "goal": {"x_m": 280.0, "y_m": 50.0},
/// ...     "planner": {"total_time_s": 60.0, "intervals": 10}})
/// >>> s.start.tolist(), s.total_time_s
/// ([20.0, 50.0, 0.0, 0.0], 60.0)
#[pyclass(module = "dgpmp2.planning", name = "Scenario", frozen)]
pub struct PyScenario(pub Scenario);

#[pymethods]
impl PyScenario {
    /// Reads a scenario file (a map image is read relative to it).
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        Ok(PyScenario(Scenario::load(&path).map_err(planning_err)?))
    }

    /// A scenario from TOML text; files it names are read relative to `base_dir`.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = ".", name = "scenario"))]
    fn from_toml(text: &str, base_dir: &str, name: &str) -> PyResult<Self> {
        Ok(PyScenario(Scenario::from_toml(text, Path::new(base_dir), name).map_err(planning_err)?))
    }

    /// A scenario from a dict of the TOML file's shape.
    #[staticmethod]
    #[pyo3(signature = (spec, base_dir = ".", name = "scenario"))]
    fn from_dict(spec: &Bound<'_, PyDict>, base_dir: &str, name: &str) -> PyResult<Self> {
        let text = toml::to_string(&to_toml("scenario", spec.as_any())?)
            .map_err(|e| PyValueError::new_err(format!("scenario: {e}")))?;
        Scenario::from_toml(&text, Path::new(base_dir), name).map(PyScenario).map_err(|e| {
            // the TOML text is ours, not the user's: keep the message, not the snippet of it
            let message = e.to_string();
            let kept: Vec<&str> = message
                .lines()
                .filter(|l| !l.trim_start().starts_with('|') && !l.contains(" | ") && !l.contains("TOML parse error"))
                .collect();
            PyValueError::new_err(format!("scenario dict: {}", kept.join(" ").trim()))
        })
    }

    #[getter]
    fn name(&self) -> String {
        self.0.name.clone()
    }

    /// `[x, y, vx, vy]` at the start (metres, m/s; x east, y north).
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        vec_out(py, self.0.problem.start.as_slice())
    }

    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        vec_out(py, self.0.problem.goal.as_slice())
    }

    #[getter]
    fn total_time_s(&self) -> f64 {
        self.0.settings.total_time_s
    }

    #[getter]
    fn intervals(&self) -> usize {
        self.0.settings.intervals
    }

    #[getter]
    fn safety_distance_m(&self) -> f64 {
        self.0.settings.safety_distance_m
    }

    /// The map's datum `(lat, lon)` in degrees, `None` without one.
    #[getter]
    fn datum_deg(&self) -> Option<(f64, f64)> {
        self.0.datum.map(|f| f.datum_deg())
    }

    /// The targets at the start: dicts of `x_m, y_m, speed_mps, course_deg, length_m,
    /// safe_radius_m`.
    #[getter]
    fn targets<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let items = self.0.problem.targets.iter().map(|t| target_dict(py, t, &self.0.settings.dynamic));
        PyList::new(py, items.collect::<PyResult<Vec<_>>>()?)
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?}, {} targets)", self.0.name, self.0.problem.targets.len())
    }
}

fn target_dict<'py>(
    py: Python<'py>,
    t: &Target,
    model: &planning::dynamic::DynamicModel,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("x_m", t.position.x)?;
    d.set_item("y_m", t.position.y)?;
    d.set_item("speed_mps", t.speed_mps)?;
    d.set_item("course_deg", t.course_deg)?;
    d.set_item("length_m", t.size.length())?;
    d.set_item("safe_radius_m", model.safe_radius(t))?;
    Ok(d)
}

/// `(t, x, y, vx, vy)` rows as an `N × 5` array.
fn rows_out<'py>(py: Python<'py>, rows: impl Iterator<Item = [f64; 5]>) -> Bound<'py, numpy::PyArray2<f64>> {
    let rows: Vec<[f64; 5]> = rows.collect();
    let n = rows.len();
    let data: Vec<f64> = (0..5).flat_map(|j| rows.iter().map(move |r| r[j])).collect();
    mat_out(py, n, 5, &data)
}

/// Plans the scenario once, as `dgpmp2 plan` does (with `colregs=True` as `plan --colregs`): a dict
/// with the keys of `plan --json`, and `dense` (`N × 5`: t, x, y, vx, vy) and `support` (the
/// support states, same columns).
///
/// >>> from dgpmp2.planning import Scenario, plan
/// >>> s = Scenario.from_dict({"map": {"width_m": 300.0, "height_m": 100.0, "cell_m": 1.0},
/// ...     "start": {"x_m": 20.0, "y_m": 50.0}, "goal": {"x_m": 280.0, "y_m": 50.0},
/// ...     "planner": {"total_time_s": 60.0, "intervals": 10}})
/// >>> r = plan(s)
/// >>> r["feasible"], round(r["path_length_m"]), r["support"].shape
/// (True, 260, (11, 5))
#[pyfunction]
#[pyo3(signature = (scenario, colregs = false, seeds = 4, seed = 0))]
pub fn plan<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    colregs: bool,
    seeds: usize,
    seed: u64,
) -> PyResult<Bound<'py, PyAny>> {
    if !(1..=colregs::planner::MAX_SEEDS).contains(&seeds) {
        return Err(bad("seeds", seeds, &format!("[1, {}]", colregs::planner::MAX_SEEDS)));
    }
    let mut s = scenario.0.clone();
    s.settings = s.settings.resolving_encounters(&s.problem);
    let settings = colregs.then(|| ColregSettings { seeds, seed, ..Default::default() });
    let planned = py.detach(|| plan_scenario(&s, settings.as_ref())).map_err(sim_err)?;
    let mut planned = planned;
    planned.plan.timings.sdf_ms = s.sdf_ms;
    let out = to_python(py, &json::plan_json(&s, &planned))?;
    let p = &planned.plan;
    out.set_item("dense", rows_out(py, p.dense.iter().map(|(t, x)| [*t, x[0], x[1], x[2], x[3]])))?;
    let support = p.support_times.iter().zip(&p.support).map(|(t, x)| [*t, x[0], x[1], x[2], x[3]]);
    out.set_item("support", rows_out(py, support))?;
    Ok(out)
}

/// The COLREG checker on any own-ship trajectory (`N × 5`: t, x, y, vx, vy, as `plan` returns
/// it) against the scenario's targets at constant velocity: `{"compliant", "score", "verdicts"}`
/// with one verdict dict per target.
///
/// >>> import numpy as np
/// >>> from dgpmp2.planning import Scenario, check
/// >>> s = Scenario.from_dict({"map": {"width_m": 400.0, "height_m": 400.0, "cell_m": 1.0},
/// ...     "start": {"x_m": 200.0, "y_m": 20.0}, "goal": {"x_m": 200.0, "y_m": 380.0},
/// ...     "planner": {"total_time_s": 180.0},
/// ...     "targets": [{"x_m": 200.0, "y_m": 380.0, "speed_mps": 2.0, "course_deg": 180.0, "length_m": 10.0, "width_m": 4.0}]})
/// >>> t = np.linspace(0.0, 180.0, 181)
/// >>> straight = np.column_stack([t, 200.0 + 0 * t, 20.0 + 2.0 * t, 0 * t, 2.0 + 0 * t])
/// >>> v = check(straight, s)["verdicts"][0]
/// >>> v["encounter"], v["compliant"]
/// ('head_on', False)
#[pyfunction]
pub fn check_trajectory<'py>(
    py: Python<'py>,
    trajectory: MatIn<'py>,
    scenario: &PyScenario,
) -> PyResult<Bound<'py, PyAny>> {
    let m = matrix("trajectory", &trajectory)?;
    if m.ncols() != 5 || m.nrows() < 2 {
        return Err(bad("the shape of trajectory", format!("{:?}", m.shape()), "(N ≥ 2, 5): t, x, y, vx, vy"));
    }
    if (1..m.nrows()).any(|i| m[(i, 0)] <= m[(i - 1, 0)]) {
        return Err(PyValueError::new_err("trajectory: the times (column 0) must increase"));
    }
    let dense: Vec<(f64, factorgraph::nalgebra::Vector4<f64>)> = (0..m.nrows())
        .map(|i| (m[(i, 0)], factorgraph::nalgebra::Vector4::new(m[(i, 1)], m[(i, 2)], m[(i, 3)], m[(i, 4)])))
        .collect();
    let s = &scenario.0;
    let report = check(&dense, &s.problem.targets, &s.settings.dynamic, &CheckerParams::default());
    let value = serde_json::json!({
        "compliant": report.compliant,
        "score": report.score,
        "verdicts": report.verdicts.iter().map(json::verdict_json).collect::<Vec<_>>(),
    });
    to_python(py, &value)
}

fn own_model(name: &str) -> PyResult<(OwnModel, &'static str)> {
    Ok(match name {
        "perfect" => (OwnModel::Perfect, "perfect"),
        "wamv" | "3dof" => (OwnModel::ThreeDof(Default::default(), Default::default()), "wamv"),
        "telemetron" => (OwnModel::Telemetron(Default::default()), "telemetron"),
        "kinematic" => (OwnModel::Kinematic, "kinematic"),
        other => return Err(bad("model", format!("{other:?}"), "{perfect, wamv, telemetron, kinematic}")),
    })
}

/// Flies the scenario in closed loop, as `dgpmp2 sim` does: a dict with the keys of `sim --json`
/// and `log` (`t`, `own` as `N × 4` x, y, vx, vy, `heading_deg`, `speed_mps`, and `targets`
/// `N × K × 2` positions).
///
/// >>> from dgpmp2.planning import Scenario
/// >>> from dgpmp2.sim import run_mission
/// >>> s = Scenario.from_dict({"map": {"width_m": 300.0, "height_m": 100.0, "cell_m": 1.0},
/// ...     "start": {"x_m": 20.0, "y_m": 50.0}, "goal": {"x_m": 280.0, "y_m": 50.0},
/// ...     "planner": {"total_time_s": 60.0, "intervals": 10}})
/// >>> r = run_mission(s, model="wamv", replan_hz=2.0)
/// >>> r["reached_goal"], r["log"]["own"].shape[1]
/// (True, 4)
#[pyfunction]
#[pyo3(signature = (scenario, model = "perfect", colregs = false, replan_hz = 10.0, max_time_s = 300.0,
    goal_tolerance_m = None, horizon_s = None, interval_s = None, ais_interval_s = None))]
#[allow(clippy::too_many_arguments)]
pub fn run_mission<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    model: &str,
    colregs: bool,
    replan_hz: f64,
    max_time_s: f64,
    goal_tolerance_m: Option<f64>,
    horizon_s: Option<f64>,
    interval_s: Option<f64>,
    ais_interval_s: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let (model, model_name) = own_model(model)?;
    let mut s = scenario.0.clone();
    let horizon_s = horizon_s.or(s.mission.horizon_s);
    apply_interval(&mut s.settings, horizon_s, interval_s.or(s.mission.interval_s), ("horizon_s", "interval_s"))
        .map_err(sim_err)?;
    let options = MissionOptions { model, colregs, replan_hz, max_time_s, goal_tolerance_m, horizon_s, ais_interval_s };
    let (r, judged) = py.detach(|| fly_scenario(&s, &options, None)).map_err(sim_err)?;
    let planner = if colregs { "D-GPMP2-COLREGs" } else { "D-GPMP2" };
    let out = to_python(py, &json::mission_json(&s, &r, judged.as_ref(), (model_name, planner), None))?;
    let log = PyDict::new(py);
    let n = r.log.len();
    let k = r.log.iter().map(|l| l.targets.len()).max().unwrap_or(0);
    log.set_item("t", vec_out(py, &r.log.iter().map(|l| l.t).collect::<Vec<_>>()))?;
    let own: Vec<f64> =
        (0..4).flat_map(|j| r.log.iter().map(move |l| [l.own.x, l.own.y, l.velocity.x, l.velocity.y][j])).collect();
    log.set_item("own", mat_out(py, n, 4, &own))?;
    log.set_item("heading_deg", vec_out(py, &r.log.iter().map(|l| l.heading_deg).collect::<Vec<_>>()))?;
    log.set_item("speed_mps", vec_out(py, &r.log.iter().map(|l| l.speed_mps).collect::<Vec<_>>()))?;
    let targets = numpy::ndarray::Array3::from_shape_fn((n, k, 2), |(i, j, c)| {
        r.log[i].targets.get(j).map_or(f64::NAN, |p| p[c])
    });
    log.set_item("targets", numpy::IntoPyArray::into_pyarray(targets, py))?;
    out.set_item("log", log)?;
    Ok(out)
}

/// Decodes AIS sentences (`!AIVDM`/`!AIVDO`, multi-sentence messages reassembled): one dict per
/// message with the fields pyais users read (`msg_type, mmsi, lat, lon, sog, cog, heading` for
/// position reports; `msg_type, mmsi, name, callsign, ship_type, to_bow, to_stern, to_port,
/// to_starboard, draught, destination, imo` for static data; a dimension of 0 is not available, a
/// latitude, speed or course of `None` neither). `lines` is a string (one sentence per
/// line), a list of strings or a `pathlib.Path` of a file; what cannot be decoded is counted in the
/// second item.
///
/// >>> from dgpmp2.sim import decode_ais
/// >>> messages, stats = decode_ais("!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C")
/// >>> messages[0]["mmsi"], stats["decoded"]
/// (366053209, 1)
#[pyfunction]
pub fn decode_ais<'py>(
    py: Python<'py>,
    lines: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyList>, Bound<'py, PyDict>)> {
    let lines: Vec<String> = if let Ok(text) = lines.extract::<String>() {
        text.lines().map(str::to_string).collect()
    } else if let Ok(path) = lines.extract::<std::path::PathBuf>() {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{}: {e}", path.display())))?;
        text.lines().map(str::to_string).collect()
    } else {
        lines.extract().map_err(|_| PyTypeError::new_err("lines: a string, a list of strings or a file's path"))?
    };
    let mut decoder = sim::ais::AisDecoder::new();
    let out = PyList::empty(py);
    for line in &lines {
        for m in decoder.push_line(line) {
            out.append(message_dict(py, &m)?)?;
        }
    }
    let s = decoder.stats();
    let stats = PyDict::new(py);
    for (k, v) in [
        ("lines", s.lines),
        ("decoded", s.decoded),
        ("malformed", s.malformed),
        ("other_nmea", s.other_nmea),
        ("bad_checksum", s.bad_checksum),
        ("unknown_type", s.unknown_type),
        ("dropped_fragments", s.dropped_fragments),
        ("bad_position", s.bad_position),
    ] {
        stats.set_item(k, v)?;
    }
    Ok((out, stats))
}

fn message_dict<'py>(py: Python<'py>, m: &sim::ais::AisMessage) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match m {
        sim::ais::AisMessage::Position(p) => {
            d.set_item("msg_type", p.msg_type)?;
            d.set_item("mmsi", p.mmsi)?;
            d.set_item("lat", p.lat_deg)?;
            d.set_item("lon", p.lon_deg)?;
            d.set_item("sog", p.sog_knots)?;
            d.set_item("cog", p.cog_deg)?;
            d.set_item("heading", p.heading_deg)?;
            d.set_item("second", p.second)?;
            d.set_item("status", p.status)?;
            d.set_item("accuracy", p.accuracy)?;
        }
        sim::ais::AisMessage::Static(s) => {
            d.set_item("msg_type", s.msg_type)?;
            d.set_item("mmsi", s.mmsi)?;
            d.set_item("name", s.name.as_deref().map(str::trim))?;
            d.set_item("callsign", s.callsign.as_deref().map(str::trim))?;
            d.set_item("ship_type", s.ship_type)?;
            // 0 where the message has no dimensions (the message's own "not available", as pyais reads it)
            let [a, b, c, e] = s.dimensions.unwrap_or([0; 4]);
            d.set_item("to_bow", a)?;
            d.set_item("to_stern", b)?;
            d.set_item("to_port", c)?;
            d.set_item("to_starboard", e)?;
            d.set_item("draught", s.draught_m)?;
            d.set_item("destination", s.destination.as_deref().map(str::trim))?;
            d.set_item("imo", s.imo)?;
            d.set_item("part", s.part)?;
        }
    }
    Ok(d)
}

/// Registers the planning, checker, mission and AIS functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(check_trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(run_mission, m)?)?;
    m.add_function(wrap_pyfunction!(decode_ais, m)?)?;
    Ok(())
}

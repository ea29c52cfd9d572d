//! `mdl-py` owns the native half of the Python module `mdlsim` (`mdlsim._native`): scenarios,
//! missions run with the GIL released, maps handed to numpy without per-call copies, a robot's
//! statement log as columns, re-correction with another TDT, and sweeps through the engine of
//! `mdl-agents`. The typed Python facade (`python/mdlsim/__init__.py`) gives these their public
//! shape: map orientation, dtypes, the structured log array, DataFrames. This crate is a thin
//! binding over `mdl-agents` and `mdl-core` and must never be a dependency of them; bad input from
//! Python becomes `mdlsim.InputError` (a `ValueError`), never a panic.

#![warn(missing_docs)]

mod stepping;
mod sweep;

use std::error::Error as StdError;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mdl_agents::overrides::{self, Override, OverrideError};
use mdl_agents::sweep::value_text;
use mdl_agents::{MissionResult, RobotResult, Scenario};
use mdl_core::metrics::{position_error, MapMetrics};
use mdl_core::paint::{PaintMode, Painter};
use mdl_core::tdt::TdtKind;
use mdl_core::{ActionReaction, GridSpec, LocalMap};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

pyo3::create_exception!(
    mdlsim,
    InputError,
    PyValueError,
    "Bad input to mdlsim: an unknown preset, scenario key or TDT, or a value the scenario format \
     refuses. The message names the key (or argument) and the value."
);

/// An [`InputError`] with a one-line message: a TOML error's quoted source lines are dropped,
/// keeping where (its first line) and what (its last line).
fn input_error(message: impl Into<String>) -> PyErr {
    let message = message.into();
    let lines: Vec<&str> = message
        .lines()
        .map(str::trim_end)
        .filter(|l| !l.trim().is_empty())
        .collect();
    let one_line = match lines.as_slice() {
        [] => String::new(),
        [only] => only.to_string(),
        [first, .., last] => format!("{first}: {}", last.trim()),
    };
    InputError::new_err(one_line)
}

/// An error and its sources as one line, skipping a source that repeats its parent's message.
fn chain(e: &dyn StdError) -> String {
    let mut out = e.to_string();
    let mut last = out.clone();
    let mut next = e.source();
    while let Some(s) = next {
        let text = s.to_string();
        if text != last {
            out.push_str(": ");
            out.push_str(&text);
        }
        last = text;
        next = s.source();
    }
    out
}

fn repr(value: &Bound<'_, PyAny>) -> String {
    value
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "<unprintable>".into())
}

fn tdt_by_name(tdt: &str) -> PyResult<TdtKind> {
    TdtKind::from_name(tdt).map_err(|_| {
        input_error(format!(
            "tdt = {tdt:?}: not a TDT; valid names are {}",
            TdtKind::NAMES.join(", ")
        ))
    })
}

/// A Python value as a TOML value (what a scenario file could hold), naming `what` on failure.
fn to_toml(value: &Bound<'_, PyAny>, what: &str) -> PyResult<toml::Value> {
    use toml::Value;
    let refuse = |why: &str| input_error(format!("{what} = {}: {why}", repr(value)));
    // bool before int: Python's bool is an int.
    if value.is_instance_of::<PyBool>() {
        return Ok(Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return value
            .extract::<i64>()
            .map(Value::Integer)
            .map_err(|_| refuse("integer out of the 64-bit range"));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(value.extract()?));
    }
    if let Ok(s) = value.cast::<PyString>() {
        return Ok(Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            let Ok(k) = k.extract::<String>() else {
                return Err(refuse("table keys must be strings"));
            };
            let inner = format!("{what}.{k}");
            table.insert(k, to_toml(&v, &inner)?);
        }
        return Ok(Value::Table(table));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, v) in value.try_iter()?.enumerate() {
            items.push(to_toml(&v?, &format!("{what}[{i}]"))?);
        }
        return Ok(Value::Array(items));
    }
    // numpy scalars (np.float64 is a float already; np.int64, np.bool_ are not ints).
    if value.hasattr("item")? && value.hasattr("dtype")? {
        let item = value.call_method0("item")?;
        if !item.is(value) {
            return to_toml(&item, what);
        }
    }
    if value.is_none() {
        return Err(refuse("None is not a scenario value"));
    }
    Err(refuse(
        "not a scenario value (use a bool, int, float, str, list or dict)",
    ))
}

/// A TOML value as a Python object.
fn from_toml<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    use toml::Value;
    Ok(match value {
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        Value::Float(f) => f.into_pyobject(py)?.into_any(),
        Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let list = PyList::empty(py);
            for v in a {
                list.append(from_toml(py, v)?)?;
            }
            list.into_any()
        }
        Value::Table(t) => {
            let dict = PyDict::new(py);
            for (k, v) in t {
                dict.set_item(k, from_toml(py, v)?)?;
            }
            dict.into_any()
        }
    })
}

/// The override `key = value` from Python, checked as a key path.
fn override_of(key: &str, value: &Bound<'_, PyAny>) -> PyResult<Override> {
    let v = to_toml(value, key)?;
    let arg = format!("{key}={}", value_text(&v));
    Override::new(key, v, &arg).map_err(|e| override_error(key, value, &e))
}

fn override_error(key: &str, value: &Bound<'_, PyAny>, e: &OverrideError) -> PyErr {
    match e {
        OverrideError::Invalid { why, .. } => {
            input_error(format!("cannot set `{key}` to {}: {why}", repr(value)))
        }
        OverrideError::Internal(why) => input_error(why.clone()),
    }
}

/// A scenario by preset name or file path; `dir` is tried for a relative path that is not found
/// as given (a grid file's directory).
fn load_scenario(name: &str, dir: Option<&Path>) -> PyResult<Scenario> {
    // A relative path not found as given is tried beside the grid file.
    let beside = dir
        .map(|d| d.join(name))
        .filter(|p| !Path::new(name).exists() && p.is_file());
    let found = match &beside {
        Some(p) => Scenario::from_file(p),
        None => Scenario::load(name),
    };
    // Sized before it is read: a huge file is refused, not loaded.
    found.map_err(|e| match e {
        mdl_agents::ScenarioError::Read { .. } | mdl_agents::ScenarioError::NotFound { .. } => {
            input_error(e.to_string())
        }
        _ if mdl_agents::presets::preset_text(name).is_some() => {
            input_error(format!("preset {name}: {}", chain(&e)))
        }
        _ => {
            let path = beside.unwrap_or_else(|| PathBuf::from(name));
            input_error(format!("scenario {}: {}", path.display(), chain(&e)))
        }
    })
}

/// Runs `work` on a thread of its own while this one, without the GIL, looks every 20 ms for a
/// signal Python wants handled (Ctrl-C): the handler's exception (KeyboardInterrupt) makes the
/// `stop` that `work` is given say so, and is returned as the `Err` once `work` has ended.
fn interruptibly<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&(dyn Fn() -> bool + Sync)) -> T + Send,
) -> PyResult<T> {
    let stop = std::sync::atomic::AtomicBool::new(false);
    let mut signal = None;
    let result = py.detach(|| {
        std::thread::scope(|scope| {
            let running = scope.spawn(|| work(&|| stop.load(std::sync::atomic::Ordering::Relaxed)));
            while !running.is_finished() {
                std::thread::sleep(std::time::Duration::from_millis(20));
                if signal.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        signal = Some(e);
                        stop.store(true, std::sync::atomic::Ordering::Relaxed);
                    }
                }
            }
            running.join()
        })
    });
    if let Some(e) = signal {
        return Err(e);
    }
    match result {
        Ok(r) => Ok(r),
        Err(panic) => std::panic::resume_unwind(panic),
    }
}

/// A mission's setting: everything `run()` needs, as the scenario file format describes it.
#[pyclass(name = "Scenario", module = "mdlsim._native")]
#[derive(Clone)]
struct PyScenario {
    inner: Scenario,
}

#[pymethods]
impl PyScenario {
    /// Parses and validates a scenario file's text.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Scenario::from_toml_str(text)
            .map(|inner| PyScenario { inner })
            .map_err(|e| input_error(format!("scenario: {}", chain(&e))))
    }

    /// Reads a scenario file (or a preset, by name).
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        let name = path.to_string_lossy().to_string();
        if !path.is_file() {
            return Err(input_error(format!(
                "path = {name:?}: no such scenario file"
            )));
        }
        load_scenario(&name, None).map(|inner| PyScenario { inner })
    }

    /// A shipped scenario by name.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        match mdl_agents::preset(name) {
            Some(s) => s
                .map(|inner| PyScenario { inner })
                .map_err(|e| input_error(format!("preset {name}: {}", chain(&e)))),
            None => Err(input_error(format!(
                "preset = {name:?}: not a preset; valid names are {}",
                mdl_agents::preset_names().join(", ")
            ))),
        }
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    #[setter]
    fn set_seed(&mut self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let seed = (!value.is_instance_of::<PyBool>())
            .then(|| value.extract::<u64>().ok())
            .flatten()
            .ok_or_else(|| {
                input_error(format!(
                    "seed = {}: must be an integer from 0 to 2**64 - 1",
                    repr(value)
                ))
            })?;
        self.inner.seed = seed;
        Ok(())
    }

    #[getter]
    fn tdt(&self) -> String {
        self.inner.tdt.clone()
    }

    #[getter]
    fn robot_count(&self) -> usize {
        self.inner.robots.len()
    }

    /// Sets one key (a dotted path as in docs/scenarios.md, arrays by index: `robots.0.start.x`)
    /// and validates the whole scenario like a file; on failure nothing changes.
    fn set(&mut self, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let o = override_of(key, value)?;
        self.inner =
            overrides::apply(&self.inner, &[o]).map_err(|e| override_error(key, value, &e))?;
        Ok(())
    }

    /// The scenario in the file format.
    fn to_toml(&self) -> String {
        self.inner.to_toml_string()
    }

    fn copy(&self) -> Self {
        self.clone()
    }

    /// Runs the mission to its end with the GIL released. Ctrl-C (any pending signal handler
    /// that raises) stops it within a few hundredths of a second and raises, leaving the
    /// process as it was. `programs` maps robot indices to Python callables that drive those
    /// robots (see `stepping`); the callable's exception ends the mission and is raised.
    #[pyo3(signature = (programs=None))]
    fn run(&self, py: Python<'_>, programs: Option<&Bound<'_, PyDict>>) -> PyResult<PyMission> {
        if let Some(programs) = programs {
            let programs = stepping::programs_of(&self.inner, programs)?;
            return stepping::run_with_programs(py, &self.inner, programs);
        }
        let scenario = &self.inner;
        let result = interruptibly(py, |stop| mdl_agents::run_until(scenario, stop))?
            .map_err(|e| input_error(format!("scenario {}: {}", self.inner.name, chain(&e))))?;
        PyMission::new(
            py,
            &self.inner.name,
            result,
            Some(Arc::new(self.inner.clone())),
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, seed={}, tdt={:?}, robots={})",
            self.inner.name,
            self.inner.seed,
            self.inner.tdt,
            self.inner.robots.len()
        )
    }
}

/// One band of a map as a numpy (height, width) array.
type Band = Py<PyArray2<u8>>;

/// A band as a (height, width) array, row 0 at y = origin (storage order; the facade flips).
fn grid_array<'py>(py: Python<'py>, spec: &GridSpec, cells: Vec<u8>) -> PyResult<Band> {
    let shape = [spec.height as usize, spec.width as usize];
    Ok(cells.into_pyarray(py).reshape(shape)?.unbind())
}

fn json<T: serde::Serialize + ?Sized>(value: &T) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| input_error(format!("cannot write JSON: {e}")))
}

/// One robot's share of a mission, its maps already numpy arrays.
#[pyclass(name = "RobotResult", module = "mdlsim._native", frozen)]
struct PyRobot {
    #[pyo3(get)]
    raw_occupancy: Band,
    #[pyo3(get)]
    raw_known: Band,
    #[pyo3(get)]
    corrected_occupancy: Band,
    #[pyo3(get)]
    corrected_known: Band,
    #[pyo3(get)]
    global_occupancy: Band,
    #[pyo3(get)]
    global_known: Band,
    /// The global map against the truth, as `mdlsim export --map coverage` writes it.
    #[pyo3(get)]
    coverage: Band,
    /// The mission this robot's result is part of (its log, true locations, path, the truth),
    /// shared with the `PyMission` and its other robots.
    mission: Arc<MissionResult>,
    index: usize,
    /// The scenario the mission ran, when known: the engines that fit poses re-correct with the
    /// robot's own error model from it ([`Scenario::engine_for`]), else with the defaults.
    scenario: Option<Arc<Scenario>>,
    /// Metrics, counters and poses as JSON (the facade parses it once).
    #[pyo3(get)]
    summary_json: String,
}

impl PyRobot {
    fn new(
        py: Python<'_>,
        mission: &Arc<MissionResult>,
        index: usize,
        scenario: Option<Arc<Scenario>>,
    ) -> PyResult<Self> {
        let r = &mission.robots[index];
        let summary = mdl_report::summary::robot_summary(index, r);
        let spec = *r.raw.spec();
        let coverage = mission.truth.coverage_cells(r.global.view());
        Ok(PyRobot {
            raw_occupancy: grid_array(py, &spec, r.raw.occupancy().to_vec())?,
            raw_known: grid_array(py, &spec, r.raw.known().to_vec())?,
            corrected_occupancy: grid_array(py, &spec, r.corrected.occupancy().to_vec())?,
            corrected_known: grid_array(py, &spec, r.corrected.known().to_vec())?,
            coverage: grid_array(py, &spec, coverage)?,
            global_occupancy: grid_array(py, &r.global.spec, r.global.occupancy.clone())?,
            global_known: grid_array(py, &r.global.spec, r.global.known.clone())?,
            mission: Arc::clone(mission),
            index,
            scenario,
            summary_json: json(&summary)?,
        })
    }

    fn result(&self) -> &RobotResult {
        &self.mission.robots[self.index]
    }
}

fn f64_column(py: Python<'_>, v: Vec<f64>) -> Py<PyAny> {
    v.into_pyarray(py).into_any().unbind()
}

#[pymethods]
impl PyRobot {
    /// The statements as JSON, one object per statement in the layout of `mdl_core::Mds`.
    fn statements_json(&self) -> PyResult<String> {
        json(self.result().log.statements())
    }

    /// The fixes applied to the log as JSON (`mdl_core::log::AppliedFix`).
    fn fixes_json(&self) -> PyResult<String> {
        json(self.result().log.applied_fixes())
    }

    /// The robot's poses over time as columns: `time` (s), the true pose `x`, `y`, `heading`
    /// (radians, unwrapped) and the believed pose `believed_x`, `believed_y`,
    /// `believed_heading`; one sample whenever either changed.
    fn path_columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let column = |f: &dyn Fn(&mdl_agents::PathSample) -> f64| -> Vec<f64> {
            self.result().path.iter().map(f).collect()
        };
        d.set_item("time", f64_column(py, column(&|p| p.time)))?;
        d.set_item("x", f64_column(py, column(&|p| p.true_pose.x)))?;
        d.set_item("y", f64_column(py, column(&|p| p.true_pose.y)))?;
        d.set_item("heading", f64_column(py, column(&|p| p.true_pose.heading)))?;
        d.set_item("believed_x", f64_column(py, column(&|p| p.believed.x)))?;
        d.set_item("believed_y", f64_column(py, column(&|p| p.believed.y)))?;
        d.set_item(
            "believed_heading",
            f64_column(py, column(&|p| p.believed.heading)),
        )?;
        Ok(d)
    }

    /// Where the robot truly was at each statement: float64 (statements, 2), x then y.
    fn true_locations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let true_locations = &self.result().true_locations;
        let flat: Vec<f64> = true_locations.iter().flatten().copied().collect();
        flat.into_pyarray(py).reshape([true_locations.len(), 2])
    }

    /// The log as columns (a dict of equally long numpy arrays and lists; see docs/python.md).
    fn log_columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let log = &self.result().log;
        let n = log.len();
        let ring = log
            .statements()
            .iter()
            .filter_map(|m| match &m.action_reaction {
                Some(ActionReaction::SonarRing { ranges }) => Some(ranges.len()),
                _ => None,
            })
            .max()
            .unwrap_or(0);
        // Seconds on the robot's clock (Eq. 20).
        let mut time: Vec<f64> = Vec::with_capacity(n);
        let (mut x, mut y, mut theta) = (Vec::new(), Vec::new(), Vec::new());
        let mut config = Vec::with_capacity(n);
        let mut kind = Vec::with_capacity(n);
        let mut brush = Vec::with_capacity(n);
        let (mut commanded, mut reported) = (Vec::new(), Vec::new());
        let mut waypoint = Vec::with_capacity(n);
        let mut ranges = vec![f64::NAN; n * ring];
        let (mut dx, mut dy, mut dtheta) = (Vec::new(), Vec::new(), Vec::new());
        let mut own = Vec::with_capacity(n);
        for (i, (m, c)) in log.corrected(0..n).enumerate() {
            time.push(m.time.0);
            let loc = m.position.location;
            x.push(loc.map_or(f64::NAN, |l| l.x));
            y.push(loc.map_or(f64::NAN, |l| l.y));
            theta.push(m.position.rotation.unwrap_or(f64::NAN));
            config.push(m.position.config.map_or(-1, |c| i32::from(c.0)));
            let nan = f64::NAN;
            let (k, cmd, rep, wp) = match &m.action_reaction {
                None => ("none", nan, nan, -1),
                Some(ActionReaction::Move {
                    commanded,
                    reported,
                }) => ("move", *commanded, reported.unwrap_or(nan), -1),
                Some(ActionReaction::Rotate {
                    commanded,
                    reported,
                }) => ("rotate", *commanded, reported.unwrap_or(nan), -1),
                Some(ActionReaction::SonarRing { ranges: r }) => {
                    for (j, v) in r.iter().enumerate() {
                        ranges[i * ring + j] = v.unwrap_or(f64::INFINITY);
                    }
                    ("sonar_ring", nan, nan, -1)
                }
                Some(ActionReaction::Laser { range, .. }) => {
                    ("laser", nan, range.unwrap_or(f64::INFINITY), -1)
                }
                Some(ActionReaction::Contact { hit }) => {
                    ("contact", nan, if *hit { 1.0 } else { 0.0 }, -1)
                }
                Some(ActionReaction::WaypointFix { answer }) => match answer {
                    Some(a) => ("waypoint_fix", nan, a.range, i64::from(a.waypoint)),
                    None => ("waypoint_fix", nan, nan, -1),
                },
                Some(ActionReaction::System { .. }) => ("system", nan, nan, -1),
            };
            kind.push(k);
            commanded.push(cmd);
            reported.push(rep);
            waypoint.push(wp);
            brush.push(
                serde_json::to_value(m.brush.kind)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_string))
                    .unwrap_or_default(),
            );
            dx.push(c.dx);
            dy.push(c.dy);
            dtheta.push(c.dtheta);
            own.push(m.corfac.pose.is_some());
        }
        let d = PyDict::new(py);
        d.set_item("time", time.into_pyarray(py))?;
        d.set_item("x", f64_column(py, x))?;
        d.set_item("y", f64_column(py, y))?;
        d.set_item("theta", f64_column(py, theta))?;
        d.set_item("config", config.into_pyarray(py))?;
        d.set_item("kind", kind)?;
        d.set_item("commanded", f64_column(py, commanded))?;
        d.set_item("reported", f64_column(py, reported))?;
        d.set_item("waypoint", waypoint.into_pyarray(py))?;
        d.set_item("ranges", ranges.into_pyarray(py).reshape([n, ring])?)?;
        d.set_item("brush", brush)?;
        d.set_item("dx", f64_column(py, dx))?;
        d.set_item("dy", f64_column(py, dy))?;
        d.set_item("dtheta", f64_column(py, dtheta))?;
        d.set_item("own_correction", PyArray1::from_vec(py, own))?;
        Ok(d)
    }

    /// Re-corrects a copy of the log with another TDT and repaints it (GIL released): the
    /// corrected occupancy and known bands (storage order) and, as JSON, their metrics with the
    /// re-corrected statements' `position_error`. The raw record and this robot's own maps do
    /// not change.
    fn repaint<'py>(&self, py: Python<'py>, tdt: &str) -> PyResult<(Band, Band, String)> {
        let engine = match &self.scenario {
            Some(s) => s.engine_for(tdt, self.index).map_err(|_| {
                input_error(format!(
                    "tdt = {tdt:?}: not a TDT; valid names are {}",
                    TdtKind::NAMES.join(", ")
                ))
            })?,
            None => tdt_by_name(tdt)?,
        };
        let r = self.result();
        let mut log = r.log.clone();
        let (spec, truth, true_locations) = (&r.spec, &self.mission.truth, &r.true_locations);
        let grid = truth.spec;
        type Repainted = (LocalMap, MapMetrics, Option<f64>);
        let painted = py.detach(move || -> Result<Repainted, String> {
            log.reapply(&engine).map_err(|e| chain(&e))?;
            let painter = Painter::new(spec).map_err(|e| chain(&e))?;
            let mut map = LocalMap::new(grid).map_err(|e| chain(&e))?;
            painter.paint_log(&log, PaintMode::Corrected, &mut map);
            let metrics = MapMetrics::compute(map.view(), truth).map_err(|e| chain(&e))?;
            let error = position_error(&log, true_locations, PaintMode::Corrected)
                .map_err(|e| chain(&e))?;
            Ok((map, metrics, error))
        });
        let (map, metrics, error) =
            painted.map_err(|e| input_error(format!("tdt = {tdt:?}: {e}")))?;
        let mut scored = serde_json::to_value(&metrics).map_err(|e| input_error(e.to_string()))?;
        scored["position_error"] = serde_json::json!(error);
        Ok((
            grid_array(py, &grid, map.occupancy().to_vec())?,
            grid_array(py, &grid, map.known().to_vec())?,
            json(&scored)?,
        ))
    }
}

/// What a mission gave.
#[pyclass(name = "MissionResult", module = "mdlsim._native", frozen)]
struct PyMission {
    #[pyo3(get)]
    truth: Band,
    #[pyo3(get)]
    robots: Vec<Py<PyRobot>>,
    /// Grid geometry: width, height, resolution (world units per cell), origin x, origin y.
    #[pyo3(get)]
    grid: (u32, u32, f64, f64, f64),
    /// What ended the mission, its simulated duration (seconds), seed, TDT, radio counters and
    /// per-robot metrics, as JSON.
    #[pyo3(get)]
    summary_json: String,
    /// The scenario's name and the whole result, kept for pickling (`to_json`): the arrays
    /// above are handed to numpy and cannot be turned back into a result.
    name: String,
    source: Arc<MissionResult>,
    /// The scenario the mission ran, when known (kept in the pickle as TOML).
    scenario: Option<Arc<Scenario>>,
}

#[pymethods]
impl PyMission {
    /// The whole result as JSON (every float to the same bits): what a pickle holds.
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        let source = Arc::clone(&self.source);
        py.detach(move || serde_json::to_string(&*source))
            .map_err(|e| input_error(format!("result: cannot write it as JSON: {e}")))
    }

    /// The name of the scenario the mission ran.
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }

    /// The scenario the mission ran as TOML, when known (what a pickle keeps beside the JSON).
    fn scenario_toml(&self) -> Option<String> {
        self.scenario.as_ref().map(|s| s.to_toml_string())
    }

    /// A result back from [`PyMission::to_json`], with its scenario's TOML when known.
    #[staticmethod]
    #[pyo3(signature = (name, text, scenario=None))]
    fn from_json(py: Python<'_>, name: &str, text: &str, scenario: Option<&str>) -> PyResult<Self> {
        let r: MissionResult = serde_json::from_str(text)
            .map_err(|e| input_error(format!("result of {name}: not a result's JSON: {e}")))?;
        let scenario = scenario
            .map(|t| {
                Scenario::from_toml_str(t).map(Arc::new).map_err(|e| {
                    input_error(format!("result of {name}: its scenario: {}", chain(&e)))
                })
            })
            .transpose()?;
        PyMission::new(py, name, r, scenario)
    }
}

impl PyMission {
    fn new(
        py: Python<'_>,
        name: &str,
        r: MissionResult,
        scenario: Option<Arc<Scenario>>,
    ) -> PyResult<Self> {
        // The facade adds the robots' own summaries (each parsed once) as `robots`.
        let summary = mdl_report::summary::team_summary(name, &r);
        let spec = r.truth.spec;
        let source = Arc::new(r);
        let robots = (0..source.robots.len())
            .map(|i| Py::new(py, PyRobot::new(py, &source, i, scenario.clone())?))
            .collect::<PyResult<Vec<_>>>()?;
        Ok(PyMission {
            truth: grid_array(py, &spec, source.truth.occupied.clone())?,
            robots,
            grid: (
                spec.width,
                spec.height,
                spec.resolution,
                spec.origin_x,
                spec.origin_y,
            ),
            summary_json: json(&summary)?,
            name: name.to_string(),
            source,
            scenario,
        })
    }
}

/// The shipped scenario names.
#[pyfunction]
fn presets() -> Vec<&'static str> {
    mdl_agents::preset_names()
}

/// The valid TDT names.
#[pyfunction]
fn tdt_names() -> Vec<&'static str> {
    TdtKind::NAMES.to_vec()
}

/// A Python value (dict) as TOML text, for grids given as dicts.
#[pyfunction]
fn toml_text(value: &Bound<'_, PyAny>) -> PyResult<String> {
    match to_toml(value, "grid")? {
        toml::Value::Table(t) => toml::to_string(&t)
            .map_err(|e| input_error(format!("grid: cannot write it as TOML: {e}"))),
        _ => Err(input_error(format!(
            "grid = {}: must be a dict (a grid file's tables)",
            repr(value)
        ))),
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<PyScenario>()?;
    m.add_class::<PyMission>()?;
    m.add_class::<PyRobot>()?;
    m.add_class::<stepping::PyStepper>()?;
    m.add_function(wrap_pyfunction!(stepping::command_names, m)?)?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(tdt_names, m)?)?;
    m.add_function(wrap_pyfunction!(toml_text, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_plan, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_jobs, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_finish, m)?)?;
    Ok(())
}

//! Robots driven from Python: a callable as a robot's program in `Scenario.run(programs=…)`
//! ([`PyProgram`]), and a mission stepped slice by slice ([`PyStepper`], under the facade's
//! PettingZoo environment in `python/mdlsim/env.py`). Both hand Python the robot's observation
//! from `mdl_agents::stepping::observation` — its agent and perceived values, never ground truth —
//! and read back one action in the forms [`action_of`] accepts.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use mdl_agents::programs::external::{Action, Controller, External, Outcome};
use mdl_agents::programs::Program;
use mdl_agents::robot::Robot;
use mdl_agents::runner::RobotStatus;
use mdl_agents::stepping::{observation, Observation, Stepped, Stepper, StepperConfig};
use mdl_agents::{MissionHooks, Scenario, ScenarioError};
use mdl_core::GridSpec;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};

use crate::{chain, grid_array, input_error, json, repr, Band, PyMission, PyScenario};

/// The commands an action can name, in the order the environment's `Discrete` space numbers
/// them. `hold` is the stepper's own and not among them.
pub(crate) const COMMANDS: [&str; 10] = [
    "idle", "wait", "move", "rotate", "sonar", "contact", "query", "fix", "deploy", "finish",
];

fn command(name: &str, amount: Option<f64>, shown: &str) -> PyResult<Action> {
    let needs = |what: &str| {
        input_error(format!(
            "action {shown}: `{name}` needs an amount ({what}), as (\"{name}\", value)"
        ))
    };
    Ok(match name {
        "idle" => Action::Idle,
        "wait" => Action::Wait {
            seconds: amount.ok_or_else(|| needs("seconds"))?,
        },
        "move" => Action::Move {
            distance: amount.ok_or_else(|| needs("world units"))?,
        },
        "rotate" => Action::Rotate {
            angle: amount.ok_or_else(|| needs("radians"))?,
        },
        "sonar" => Action::Sonar,
        "contact" => Action::Contact,
        "query" => Action::Query,
        "fix" => Action::Fix,
        "deploy" => Action::Deploy,
        "finish" => Action::Finish,
        _ => {
            return Err(input_error(format!(
                "action {shown}: no command `{name}`; the commands are {}, and (\"send\", text)",
                COMMANDS.join(", ")
            )))
        }
    })
}

fn finite(value: &Bound<'_, PyAny>, shown: &str) -> PyResult<f64> {
    // A numpy array of one value (a Box space's sample) counts as its value.
    let v: f64 = match value.extract::<f64>() {
        Ok(v) => v,
        Err(_) => {
            let items: Vec<f64> = value
                .extract()
                .map_err(|_| input_error(format!("action {shown}: the amount must be a number")))?;
            match items.as_slice() {
                [v] => *v,
                _ => {
                    return Err(input_error(format!(
                        "action {shown}: the amount must be one number"
                    )))
                }
            }
        }
    };
    if v.is_finite() {
        Ok(v)
    } else {
        Err(input_error(format!(
            "action {shown}: the amount must be finite"
        )))
    }
}

/// A note's text from Python: a str (or UTF-8 bytes).
fn note_text(value: &Bound<'_, PyAny>, shown: &str) -> PyResult<Action> {
    let text: String = match value.extract::<String>() {
        Ok(t) => t,
        Err(_) => {
            let bytes: Vec<u8> = value.extract().map_err(|_| {
                input_error(format!(
                    "action {shown}: `send` takes a text, as (\"send\", \"…\")"
                ))
            })?;
            String::from_utf8(bytes)
                .map_err(|_| input_error(format!("action {shown}: a note's bytes must be UTF-8")))?
        }
    };
    Ok(Action::Send { text })
}

/// One action from Python: `None` (none: the robot waits), a command name (`"sonar"`), a pair
/// (`("move", 4.0)`, `("send", "text")`), or the environment's dict `{"command": index or name,
/// "amount": value}` (`{"command": "send", "text": …}`).
pub(crate) fn action_of(value: &Bound<'_, PyAny>) -> PyResult<Option<Action>> {
    if value.is_none() {
        return Ok(None);
    }
    let shown = repr(value);
    // The command and its argument: an amount, or for `send` a text.
    let (name, argument) = if value.is_instance_of::<PyString>() {
        (value.clone(), None)
    } else if let Ok(t) = value.cast::<PyTuple>() {
        match t.len() {
            1 => (t.get_item(0)?, None),
            2 => (t.get_item(0)?, Some(t.get_item(1)?)),
            _ => {
                return Err(input_error(format!(
                    "action {shown}: a tuple is (command, amount)"
                )))
            }
        }
    } else if let Ok(d) = value.cast::<PyDict>() {
        let Some(name) = d.get_item("command")? else {
            return Err(input_error(format!(
                "action {shown}: a dict action has a `command`"
            )));
        };
        let key = if name.extract::<String>().is_ok_and(|n| n == "send") {
            "text"
        } else {
            "amount"
        };
        (name, d.get_item(key)?)
    } else {
        return Err(input_error(format!(
            "action {shown}: an action is None, a command name, (command, amount) or \
             {{\"command\": …, \"amount\": …}}"
        )));
    };
    let name: String = if let Ok(i) = name.extract::<i64>() {
        match usize::try_from(i).ok().and_then(|i| COMMANDS.get(i)) {
            Some(n) => n.to_string(),
            None => {
                return Err(input_error(format!(
                    "action {shown}: command {i} is not in 0..{}",
                    COMMANDS.len()
                )))
            }
        }
    } else {
        name.extract::<String>()
            .map_err(|_| input_error(format!("action {shown}: the command is a name or an index")))?
            .to_ascii_lowercase()
    };
    if name == "send" {
        let Some(text) = argument else {
            return Err(input_error(format!(
                "action {shown}: `send` takes a text, as (\"send\", \"…\")"
            )));
        };
        return note_text(&text, &shown).map(Some);
    }
    let amount = argument.map(|a| finite(&a, &shown)).transpose()?;
    command(&name, amount, &shown).map(Some)
}

/// An observation as Python sees it: a dict parsed from its JSON, maps stripped (the stepper
/// hands them over as arrays).
fn observation_dict<'py>(py: Python<'py>, o: &Observation) -> PyResult<Bound<'py, PyAny>> {
    let mut plain = o.clone();
    plain.maps = None;
    py.import("json")?.call_method1("loads", (json(&plain)?,))
}

/// A Python callable as a robot's program: called with the robot's observation each time the
/// robot is ready for a command, it returns the action.
struct PyProgram {
    robot: u32,
    callable: Py<PyAny>,
    /// The first exception the callable raised (or a bad action): it ends the mission.
    failure: Arc<Mutex<Option<PyErr>>>,
}

impl Controller for PyProgram {
    fn decide(&mut self, robot: &Robot, last: &Outcome) -> Action {
        let mut failure = self
            .failure
            .lock()
            .expect("never poisoned: nothing panics holding it");
        if failure.is_some() {
            return Action::Finish;
        }
        let decided = Python::attach(|py| -> PyResult<Action> {
            let o = observation(robot, RobotStatus::Held, robot.clock(), last, false);
            let ret = self.callable.call1(py, (observation_dict(py, &o)?,))?;
            action_of(ret.bind(py))
                .map(|a| a.unwrap_or(Action::Idle))
                .map_err(|e| input_error(format!("program of robot {}: {e}", self.robot)))
        });
        decided.unwrap_or_else(|e| {
            *failure = Some(e);
            Action::Finish
        })
    }
}

/// `programs` of `Scenario.run`: robot index → callable, checked against the scenario.
pub(crate) fn programs_of(
    scenario: &Scenario,
    programs: &Bound<'_, PyDict>,
) -> PyResult<Vec<(u32, Py<PyAny>)>> {
    let n = scenario.robots.len();
    let mut out = Vec::new();
    for (key, callable) in programs.iter() {
        let robot: u32 = key.extract().map_err(|_| {
            input_error(format!(
                "programs: key {} is not a robot index (0 to {})",
                repr(&key),
                n.saturating_sub(1)
            ))
        })?;
        if robot as usize >= n {
            return Err(input_error(format!(
                "programs: robot {robot}: the scenario has robots 0 to {}",
                n.saturating_sub(1)
            )));
        }
        if !callable.is_callable() {
            return Err(input_error(format!(
                "programs: robot {robot}: {} is not callable",
                repr(&callable)
            )));
        }
        out.push((robot, callable.unbind()));
    }
    out.sort_by_key(|(r, _)| *r);
    Ok(out)
}

/// Runs `scenario` with Python programs for some robots (see [`PyProgram`]), Ctrl-C as in `run`.
pub(crate) fn run_with_programs(
    py: Python<'_>,
    scenario: &Scenario,
    programs: Vec<(u32, Py<PyAny>)>,
) -> PyResult<PyMission> {
    let failure: Arc<Mutex<Option<PyErr>>> = Arc::new(Mutex::new(None));
    let failed = Arc::clone(&failure);
    let result = crate::interruptibly(py, move |stop| {
        let mut own: Vec<Option<Box<dyn Program>>> = Vec::new();
        own.resize_with(scenario.robots.len(), || None);
        for (robot, callable) in programs {
            own[robot as usize] = Some(Box::new(External::new(PyProgram {
                robot,
                callable,
                failure: Arc::clone(&failed),
            })));
        }
        let failed_yet = || failed.lock().map(|f| f.is_some()).unwrap_or(true);
        mdl_agents::run_with(
            scenario,
            MissionHooks {
                programs: own,
                pause: None,
                stop: &|| stop() || failed_yet(),
                progress: None,
            },
        )
    })?;
    if let Some(e) = failure.lock().ok().and_then(|mut f| f.take()) {
        return Err(e);
    }
    let result =
        result.map_err(|e| input_error(format!("scenario {}: {}", scenario.name, chain(&e))))?;
    PyMission::new(py, &scenario.name, result, Some(Arc::new(scenario.clone())))
}

/// A mission stepped from Python, slice by slice (`mdl_agents::stepping`).
#[pyclass(name = "Stepper", module = "mdlsim._native")]
pub(crate) struct PyStepper {
    stepper: Mutex<Stepper>,
    name: String,
    /// The scenario stepped, for the result's re-corrections.
    scenario: Arc<Scenario>,
    grid: GridSpec,
    /// The first pause's report, until `first` takes it.
    first: Option<Stepped>,
    result: Option<Py<PyMission>>,
}

/// A report for Python: `(ended, observations, maps)` — observations as dicts in the driven
/// order, maps (with `maps=True`) as one `(local b1, local b2, global b1, global b2)` tuple of
/// (height, width) arrays per driven robot.
type Report = (bool, Py<PyAny>, Py<PyAny>);

#[pymethods]
impl PyStepper {
    /// Starts `scenario` with `driven` robots stepped every `slice` seconds of mission time.
    #[new]
    #[pyo3(signature = (scenario, driven, slice, maps=false))]
    fn new(
        py: Python<'_>,
        scenario: &PyScenario,
        driven: Vec<u32>,
        slice: f64,
        maps: bool,
    ) -> PyResult<Self> {
        let grid = scenario.inner.grid().map_err(|e| input_error(chain(&e)))?;
        let name = scenario.inner.name.clone();
        let config = StepperConfig {
            driven,
            slice,
            maps,
        };
        let sc = scenario.inner.clone();
        let (stepper, first) = py
            .detach(move || Stepper::start(sc, config))
            .map_err(|e| input_error(format!("stepper of {name}: {}", chain(&e))))?;
        Ok(PyStepper {
            stepper: Mutex::new(stepper),
            name,
            scenario: Arc::new(scenario.inner.clone()),
            grid,
            first: Some(first),
            result: None,
        })
    }

    /// The first pause (at 0 s): `(ended, observations, maps)`.
    fn first(&mut self, py: Python<'_>) -> PyResult<Report> {
        let first = self
            .first
            .take()
            .ok_or_else(|| input_error("stepper: the first pause was taken already"))?;
        self.report(py, first)
    }

    /// One action (or `None`) per driven robot; runs to the next pause or the end. Ctrl-C stops
    /// the mission within a few hundredths of a second and raises `KeyboardInterrupt`; the
    /// stepper is then ended.
    fn step(&mut self, py: Python<'_>, actions: &Bound<'_, PyList>) -> PyResult<Report> {
        let actions = actions
            .iter()
            .map(|a| action_of(&a))
            .collect::<PyResult<Vec<_>>>()?;
        let stepper = self.stepper.get_mut().expect("never poisoned");
        stepper.send(actions).map_err(|e| input_error(chain(&e)))?;
        let mut signal = None;
        let report = py.detach(|| loop {
            if let Some(r) = stepper.report_within(Duration::from_millis(20)) {
                break r;
            }
            if signal.is_none() {
                if let Err(e) = Python::attach(|py| py.check_signals()) {
                    signal = Some(e);
                    stepper.interrupt();
                }
            }
        });
        if let Some(e) = signal {
            return Err(e);
        }
        self.report(py, report)
    }

    /// Grid geometry: width, height, resolution (world units per cell), origin x, origin y.
    #[getter]
    fn grid(&self) -> (u32, u32, f64, f64, f64) {
        let g = &self.grid;
        (g.width, g.height, g.resolution, g.origin_x, g.origin_y)
    }

    /// The mission's result once it has ended (`None` before).
    fn result(&self, py: Python<'_>) -> Option<Py<PyMission>> {
        self.result.as_ref().map(|r| r.clone_ref(py))
    }
}

impl PyStepper {
    fn report(&mut self, py: Python<'_>, report: Stepped) -> PyResult<Report> {
        match report {
            Stepped::Paused(observations) => {
                let dicts = PyList::empty(py);
                let maps = PyList::empty(py);
                for o in &observations {
                    dicts.append(observation_dict(py, o)?)?;
                    if let Some(m) = &o.maps {
                        let band = |v: &Vec<u8>| grid_array(py, &self.grid, v.clone());
                        let t: (Band, Band, Band, Band) = (
                            band(&m.local_occupancy)?,
                            band(&m.local_known)?,
                            band(&m.global_occupancy)?,
                            band(&m.global_known)?,
                        );
                        maps.append(t)?;
                    }
                }
                Ok((false, dicts.into_any().unbind(), maps.into_any().unbind()))
            }
            Stepped::Ended(result) => {
                match *result {
                    Ok(r) => {
                        if self.result.is_none() {
                            self.result = Some(Py::new(
                                py,
                                PyMission::new(
                                    py,
                                    &self.name,
                                    r,
                                    Some(Arc::clone(&self.scenario)),
                                )?,
                            )?);
                        }
                    }
                    // Stopped: the stepper was interrupted or had ended already.
                    Err(ScenarioError::Stopped { .. }) => {}
                    Err(e) => {
                        return Err(input_error(format!(
                            "scenario {}: {}",
                            self.name,
                            chain(&e)
                        )))
                    }
                }
                let empty = PyList::empty(py).into_any().unbind();
                Ok((true, empty, PyList::empty(py).into_any().unbind()))
            }
        }
    }
}

/// The command names, in the environment's numbering.
#[pyfunction]
pub(crate) fn command_names() -> Vec<&'static str> {
    COMMANDS.to_vec()
}

//! Gauss-Newton, Levenberg-Marquardt and dogleg with GTSAM's parameter classes and optimizer
//! objects (`LevenbergMarquardtOptimizer(graph, initial, params).optimize()`), the report of a
//! solve, and `Marginals`. The interpreter is released while Rust optimises (a `CustomFactor`
//! takes it back for each call of its function).

use std::time::Duration;

use factorgraph::{
    Dogleg, DoglegParams, GaussNewton, GaussNewtonParams, IterationInfo, LevenbergMarquardt, LevenbergMarquardtParams,
    Marginals, OptimizerParams, Solution, Values,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error::{IntoPy, bad, to_py};
use crate::graph::PyGraph;
use crate::values::PyValues;

/// GTSAM's verbosity names that print each iteration's error.
const ITERATION_VERBOSITIES: [&str; 6] = ["ERROR", "VALUES", "DELTA", "LINEAR", "TRYLAMBDA", "SUMMARY"];

macro_rules! params_class {
    ($ty:ident, $name:literal, { $($field:ident : $fty:ty = $default:expr, $setter:literal;)* }) => {
        #[doc = concat!("The parameters of a solve (GTSAM's `", $name, "`): attributes by their snake-case names or GTSAM's setters.\n\n",
            ">>> from dgpmp2.factorgraph import ", $name, "\n>>> p = ", $name, "()\n>>> p.setMaxIterations(20)\n>>> p.max_iterations\n20\n")]
        #[pyclass(module = "dgpmp2.factorgraph", name = $name, get_all, set_all, from_py_object)]
        #[derive(Clone)]
        pub struct $ty {
            pub max_iterations: usize,
            pub relative_error_tol: f64,
            pub absolute_error_tol: f64,
            pub error_tol: f64,
            /// Seconds after which no new iteration starts (`None`: no limit).
            pub time_budget_s: Option<f64>,
            /// GTSAM's verbosity: SILENT, TERMINATION (a line at the end) or ERROR (each iteration).
            pub verbosity: String,
            $(pub $field: $fty,)*
        }

        #[pymethods]
        impl $ty {
            #[new]
            fn new() -> Self {
                let c = OptimizerParams::default();
                $ty {
                    max_iterations: c.max_iterations,
                    relative_error_tol: c.relative_error_tol,
                    absolute_error_tol: c.absolute_error_tol,
                    error_tol: c.error_tol,
                    time_budget_s: None,
                    verbosity: "SILENT".to_string(),
                    $($field: $default,)*
                }
            }
            #[pyo3(name = "setMaxIterations")]
            fn set_max_iterations(&mut self, v: usize) { self.max_iterations = v; }
            #[pyo3(name = "setRelativeErrorTol")]
            fn set_relative_error_tol(&mut self, v: f64) { self.relative_error_tol = v; }
            #[pyo3(name = "setAbsoluteErrorTol")]
            fn set_absolute_error_tol(&mut self, v: f64) { self.absolute_error_tol = v; }
            #[pyo3(name = "setErrorTol")]
            fn set_error_tol(&mut self, v: f64) { self.error_tol = v; }
            #[pyo3(name = "setVerbosity")]
            fn set_verbosity(&mut self, v: &str) { self.verbosity = v.to_ascii_uppercase(); }
            #[pyo3(name = "getMaxIterations")]
            fn get_max_iterations(&self) -> usize { self.max_iterations }
            #[pyo3(name = "getRelativeErrorTol")]
            fn get_relative_error_tol(&self) -> f64 { self.relative_error_tol }
            #[pyo3(name = "getAbsoluteErrorTol")]
            fn get_absolute_error_tol(&self) -> f64 { self.absolute_error_tol }
            $(
                #[pyo3(name = $setter)]
                fn $field(&mut self, v: $fty) { self.$field = v; }
            )*
            fn __repr__(&self) -> String {
                format!(concat!($name, "(max_iterations={}, relative_error_tol={}, absolute_error_tol={})"), self.max_iterations, self.relative_error_tol, self.absolute_error_tol)
            }
        }

        impl $ty {
            fn common(&self) -> PyResult<OptimizerParams> {
                let time_budget = match self.time_budget_s {
                    None => None,
                    Some(s) if s.is_finite() && s >= 0.0 => Some(Duration::from_secs_f64(s)),
                    Some(s) => return Err(bad("time_budget_s", s, "[0, ∞) seconds or None")),
                };
                Ok(OptimizerParams {
                    max_iterations: self.max_iterations,
                    relative_error_tol: self.relative_error_tol,
                    absolute_error_tol: self.absolute_error_tol,
                    error_tol: self.error_tol,
                    check_jacobians: None,
                    time_budget,
                })
            }
        }
    };
}

params_class!(PyGnParams, "GaussNewtonParams", {});
params_class!(PyLmParams, "LevenbergMarquardtParams", {
    lambda_initial: f64 = LevenbergMarquardtParams::default().lambda_initial, "setlambdaInitial";
    lambda_factor: f64 = LevenbergMarquardtParams::default().lambda_factor, "setlambdaFactor";
    lambda_upper_bound: f64 = LevenbergMarquardtParams::default().lambda_upper_bound, "setlambdaUpperBound";
    lambda_lower_bound: f64 = LevenbergMarquardtParams::default().lambda_lower_bound, "setlambdaLowerBound";
    diagonal_damping: bool = LevenbergMarquardtParams::default().diagonal_damping, "setDiagonalDamping";
});
params_class!(PyDoglegParams, "DoglegParams", {
    delta_initial: f64 = DoglegParams::default().delta_initial, "setDeltaInitial";
});

/// Which optimiser, with its parameters.
enum Method {
    GaussNewton(GaussNewtonParams),
    Lm(LevenbergMarquardtParams),
    Dogleg(DoglegParams),
}

fn run(py: Python<'_>, graph: &PyGraph, initial: &Values, method: Method, verbosity: &str) -> PyResult<Solution> {
    let (g, slot) = graph.build(py)?;
    let print = ITERATION_VERBOSITIES.contains(&verbosity);
    let cb = move |i: &IterationInfo| {
        if print {
            println!("iteration {}: error {}", i.iteration, i.error);
        }
    };
    let initial = initial.clone();
    let r = py.detach(move || match method {
        Method::GaussNewton(p) => GaussNewton::new(p).with_callback(cb).optimize(&g, &initial),
        Method::Lm(p) => LevenbergMarquardt::new(p).with_callback(cb).optimize(&g, &initial),
        Method::Dogleg(p) => Dogleg::new(p).with_callback(cb).optimize(&g, &initial),
    });
    slot.raise(py)?;
    let s = r.map_err(to_py)?;
    if verbosity != "SILENT" {
        let r = &s.report;
        println!(
            "converged: {:?} after {} iterations, error {} -> {}",
            r.stop_reason, r.iterations, r.initial_error, r.final_error
        );
    }
    Ok(s)
}

/// The report of a solve as a dict: iterations, linear solves, errors, stop reason, final lambda or
/// trust radius, and seconds per phase.
fn report<'py>(py: Python<'py>, s: &Solution) -> PyResult<Bound<'py, PyDict>> {
    let r = &s.report;
    let d = PyDict::new(py);
    d.set_item("iterations", r.iterations)?;
    d.set_item("linear_solves", r.linear_solves)?;
    d.set_item("initial_error", r.initial_error)?;
    d.set_item("final_error", r.final_error)?;
    d.set_item("stop_reason", format!("{:?}", r.stop_reason))?;
    d.set_item("converged", r.stop_reason.converged())?;
    d.set_item("lambda", r.lambda)?;
    d.set_item("trust_radius", r.trust_radius)?;
    let t = PyDict::new(py);
    t.set_item("symbolic", r.times.symbolic.as_secs_f64())?;
    t.set_item("linearize", r.times.linearize.as_secs_f64())?;
    t.set_item("solve", r.times.solve.as_secs_f64())?;
    t.set_item("error", r.times.error.as_secs_f64())?;
    t.set_item("total", r.times.total.as_secs_f64())?;
    d.set_item("times", t)?;
    Ok(d)
}

macro_rules! optimizer_class {
    ($ty:ident, $name:literal, $params:ty, |$p:ident| $method:expr) => {
        #[doc = concat!("GTSAM's `", $name, "(graph, initial, params=None)`: `optimize()` returns the `Values`; `report()` the solve's report.\n\n",
            ">>> from dgpmp2.factorgraph import *\n>>> g = NonlinearFactorGraph([PriorFactorPose2(0, Pose2(1.0, 2.0, 0.0), noiseModel.Unit.Create(3))])\n",
            ">>> v = Values(); v.insert(0, Pose2())\n>>> o = ", $name, "(g, v)\n>>> round(o.optimize().atPose2(0).y(), 9), o.report()['converged']\n(2.0, True)\n")]
        #[pyclass(module = "dgpmp2.factorgraph", name = $name)]
        pub struct $ty {
            graph: Py<PyGraph>,
            initial: Values,
            params: $params,
            solution: Option<Solution>,
        }

        #[pymethods]
        impl $ty {
            #[new]
            #[pyo3(signature = (graph, initial, params = None))]
            fn new(graph: Py<PyGraph>, initial: &PyValues, params: Option<$params>) -> Self {
                $ty { graph, initial: initial.0.clone(), params: params.unwrap_or_else(<$params>::new), solution: None }
            }

            /// Solves and returns the estimate.
            fn optimize(&mut self, py: Python<'_>) -> PyResult<PyValues> {
                let $p = &self.params;
                let method = $method;
                let verbosity = self.params.verbosity.clone();
                let s = run(py, &self.graph.borrow(py), &self.initial, method, &verbosity)?;
                let v = PyValues(s.values.clone());
                self.solution = Some(s);
                Ok(v)
            }

            /// Iterations of the last `optimize()` (0 before).
            fn iterations(&self) -> usize {
                self.solution.as_ref().map_or(0, |s| s.report.iterations)
            }

            /// The graph's error at the current estimate.
            fn error(&self, py: Python<'_>) -> PyResult<f64> {
                match &self.solution {
                    Some(s) => Ok(s.report.final_error),
                    None => {
                        let (g, slot) = self.graph.borrow(py).build(py)?;
                        let e = g.error(&self.initial);
                        slot.raise(py)?;
                        e.py()
                    }
                }
            }

            /// The current estimate (the initial values before `optimize()`).
            fn values(&self) -> PyValues {
                PyValues(self.solution.as_ref().map_or_else(|| self.initial.clone(), |s| s.values.clone()))
            }

            /// The last solve's report (see the module docs), `None` before `optimize()`.
            fn report<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
                self.solution.as_ref().map(|s| report(py, s)).transpose()
            }
        }
    };
}

impl PyLmParams {
    /// The library's parameters.
    pub fn rust(&self) -> PyResult<LevenbergMarquardtParams> {
        Ok(LevenbergMarquardtParams {
            common: self.common()?,
            lambda_initial: self.lambda_initial,
            lambda_factor: self.lambda_factor,
            lambda_upper_bound: self.lambda_upper_bound,
            lambda_lower_bound: self.lambda_lower_bound,
            diagonal_damping: self.diagonal_damping,
            ..Default::default()
        })
    }
}

optimizer_class!(PyGn, "GaussNewtonOptimizer", PyGnParams, |p| Method::GaussNewton(GaussNewtonParams {
    common: p.common()?
}));
optimizer_class!(PyLm, "LevenbergMarquardtOptimizer", PyLmParams, |p| Method::Lm(p.rust()?));
optimizer_class!(PyDogleg, "DoglegOptimizer", PyDoglegParams, |p| Method::Dogleg(DoglegParams {
    common: p.common()?,
    delta_initial: p.delta_initial,
    ..Default::default()
}));

/// Marginal covariances at a solution (GTSAM's `Marginals(graph, values)`).
///
/// >>> from dgpmp2.factorgraph import *
/// >>> g = NonlinearFactorGraph([PriorFactorPose2(0, Pose2(), noiseModel.Isotropic.Sigma(3, 0.5))])
/// >>> v = Values(); v.insert(0, Pose2())
/// >>> float(Marginals(g, v).marginalCovariance(0)[0, 0])
/// 0.25
#[pyclass(module = "dgpmp2.factorgraph", name = "Marginals")]
pub struct PyMarginals(Marginals);

#[pymethods]
impl PyMarginals {
    #[new]
    fn new(py: Python<'_>, graph: &PyGraph, values: &PyValues) -> PyResult<Self> {
        let (g, slot) = graph.build(py)?;
        let v = values.0.clone();
        let m = py.detach(move || Marginals::new(&g, &v));
        slot.raise(py)?;
        Ok(PyMarginals(m.map_err(to_py)?))
    }

    /// The covariance of one variable in its tangent space.
    #[pyo3(name = "marginalCovariance")]
    fn marginal_covariance<'py>(&mut self, py: Python<'py>, key: u64) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let c = self.0.covariance(factorgraph::Key(key)).py()?;
        Ok(crate::convert::mat_out(py, c.nrows(), c.ncols(), c.as_slice()))
    }

    /// The inverse of the marginal covariance.
    #[pyo3(name = "marginalInformation")]
    fn marginal_information<'py>(&mut self, py: Python<'py>, key: u64) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let c = self.0.covariance(factorgraph::Key(key)).py()?;
        let i = c.try_inverse().ok_or_else(|| bad("the marginal covariance", "singular", "invertible"))?;
        Ok(crate::convert::mat_out(py, i.nrows(), i.ncols(), i.as_slice()))
    }

    /// The joint covariance of several variables, blocks in the order of `keys`.
    #[pyo3(name = "jointMarginalCovariance")]
    fn joint_marginal_covariance<'py>(
        &mut self,
        py: Python<'py>,
        keys: Vec<u64>,
    ) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let keys: Vec<factorgraph::Key> = keys.into_iter().map(factorgraph::Key).collect();
        let c = self.0.joint_covariance(&keys).py()?;
        Ok(crate::convert::mat_out(py, c.nrows(), c.ncols(), c.as_slice()))
    }
}

/// Registers the optimiser classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<crate::fixed_lag::PyFixedLag>()?;
    m.add_class::<PyGnParams>()?;
    m.add_class::<PyLmParams>()?;
    m.add_class::<PyDoglegParams>()?;
    m.add_class::<PyGn>()?;
    m.add_class::<PyLm>()?;
    m.add_class::<PyDogleg>()?;
    m.add_class::<PyMarginals>()?;
    Ok(())
}

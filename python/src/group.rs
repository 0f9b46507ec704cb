//! The methods every Lie group class shares (retract, local coordinates, equality within a
//! tolerance, composition by `*`, pickling by exact state), written once as a macro that also
//! holds each class's own methods: pyo3 takes one `#[pymethods]` block per class.

/// `group_class!(PyType, RustType, dim, state_fn, from_state_fn, { own methods })`.
macro_rules! group_class {
    ($py:ident, $rust:ty, $dim:expr, $state:expr, $from_state:expr, { $($body:tt)* }) => {
        #[pymethods]
        impl $py {
            $($body)*

            /// `self ⊕ v`: the element moved by tangent vector `v` (GTSAM's `retract`).
            fn retract(&self, v: crate::convert::VecIn<'_>) -> PyResult<Self> {
                let d = crate::convert::fixed::<{ $dim }>("v", &v)?;
                Ok($py(factorgraph::Variable::retract(&self.0, d.as_slice())))
            }

            /// `other ⊖ self`: the tangent vector that retracts `self` onto `other`.
            #[pyo3(name = "localCoordinates")]
            fn local_coordinates<'py>(&self, py: Python<'py>, other: &Self) -> Bound<'py, numpy::PyArray1<f64>> {
                crate::convert::dvec_out(py, &factorgraph::Variable::local_vec(&self.0, &other.0))
            }

            /// Whether `other` is within `tol` of this element (largest tangent component).
            #[pyo3(signature = (other, tol = 1e-9))]
            fn equals(&self, other: &Self, tol: f64) -> bool {
                factorgraph::Variable::local_vec(&self.0, &other.0).amax() <= tol
            }

            fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
                other.extract::<PyRef<'_, $py>>().is_ok_and(|o| self.equals(&o, 1e-9))
            }

            fn __mul__(&self, other: &Self) -> Self {
                $py(self.0.compose(&other.0))
            }

            /// Tangent dimension.
            fn dim(&self) -> usize {
                $dim
            }

            fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
                let py = slf.py();
                let state: Vec<f64> = ($state)(&slf.borrow().0);
                (slf.get_type(), pyo3::types::PyTuple::empty(py), state).into_pyobject(py)
            }

            fn __setstate__(&mut self, state: Vec<f64>) -> PyResult<()> {
                self.0 = ($from_state)(&state)?;
                Ok(())
            }

            fn __copy__(&self) -> Self {
                self.clone()
            }

            fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
                self.clone()
            }
        }

        impl $py {
            /// The wrapped value.
            #[allow(dead_code)]
            pub fn inner(&self) -> $rust {
                self.0
            }
        }
    };
}

pub(crate) use group_class;

/// A pickled state of exactly `n` numbers.
pub fn state<const N: usize>(what: &str, s: &[f64]) -> pyo3::PyResult<[f64; N]> {
    <[f64; N]>::try_from(s).map_err(|_| {
        crate::error::bad(
            &format!("the pickled state of a {what}"),
            format!("{} numbers", s.len()),
            &format!("{N} numbers"),
        )
    })
}

//! The `dgpmp2` Python module's native part, `dgpmp2._native`: the factor-graph library with
//! GTSAM's Python habits (class and method names, `CustomFactor`, numpy in and out). The Python
//! package (`python/dgpmp2`) arranges it in GTSAM's namespaces and ships the type stubs.

mod convert;
mod custom;
mod error;
mod factors;
mod fixed_lag;
mod geometry2;
mod geometry3;
mod graph;
mod group;
mod isam2;
mod noise;
mod optimize;
mod planning;
mod values;

use factorgraph::Key;
use pyo3::prelude::*;

/// The key of symbol `c` with index `j` (GTSAM's `symbol('x', 3)`).
///
/// >>> from dgpmp2.factorgraph import symbol, key_string
/// >>> key_string(symbol('x', 3))
/// 'x3'
#[pyfunction]
fn symbol(c: &str, j: u64) -> PyResult<u64> {
    let mut chars = c.chars();
    match (chars.next(), chars.next()) {
        (Some(ch), None) if ch.is_ascii_graphic() => {
            if j >= 1 << 56 {
                return Err(error::bad("the symbol index", j, "[0, 2^56)"));
            }
            Ok(Key::symbol(ch, j).0)
        }
        _ => Err(error::bad("the symbol character", format!("{c:?}"), "one printable ASCII character")),
    }
}

/// A key as text: `x3` for a symbol key, the number otherwise.
///
/// >>> from dgpmp2.factorgraph import key_string, L
/// >>> key_string(L(2)), key_string(7)
/// ('l2', '7')
#[pyfunction]
fn key_string(key: u64) -> String {
    Key(key).to_string()
}

/// `(character, index)` of a symbol key, `None` for a plain key.
///
/// >>> from dgpmp2.factorgraph import symbol_parts, X
/// >>> symbol_parts(X(4)), symbol_parts(4)
/// (('x', 4), None)
#[pyfunction]
fn symbol_parts(key: u64) -> Option<(char, u64)> {
    Key(key).chr().map(|c| (c, Key(key).index()))
}

#[pymodule(gil_used = true)]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(symbol, m)?)?;
    m.add_function(wrap_pyfunction!(key_string, m)?)?;
    m.add_function(wrap_pyfunction!(symbol_parts, m)?)?;
    m.add_class::<geometry2::PyRot2>()?;
    m.add_class::<geometry2::PyPose2>()?;
    m.add_class::<geometry3::PyRot3>()?;
    m.add_class::<geometry3::PyPose3>()?;
    m.add_class::<values::PyValues>()?;
    m.add_function(wrap_pyfunction!(values::extract_pose2, m)?)?;
    m.add_function(wrap_pyfunction!(values::extract_pose3, m)?)?;
    m.add_class::<noise::PyNoiseModel>()?;
    m.add_class::<noise::PyRobustKernel>()?;
    factors::register(m)?;
    m.add_class::<graph::PyGraph>()?;
    m.add_function(wrap_pyfunction!(graph::read_g2o, m)?)?;
    m.add_function(wrap_pyfunction!(graph::write_g2o, m)?)?;
    optimize::register(m)?;
    isam2::register(m)?;
    planning::register(m)?;
    m.add("IndeterminantLinearSystemError", m.py().get_type::<error::IndeterminantLinearSystemError>())?;
    Ok(())
}

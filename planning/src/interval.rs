//! Every obstacle cost of one GP interval as one factor ([`IntervalFactor::obstacles`]): the static (eq. 9) and dynamic (eq. 21)
//! residuals of every hull circle at the interval's first support state and at its interpolated
//! states (paper Fig. 12), stacked.
//!
//! The cost is the same sum of squares as one [`StaticObstacle`] / [`DynamicObstacle`] factor per
//! circle, target and time (each row keeps its own sigma); stacking them turns some 250 one-row
//! factors of a 20-interval plan into 21 factors, so the optimiser looks up two states instead of
//! two per row and scatters one dense 8 × 8 block per interval. An interpolated row's Jacobian is
//! the chain rule through the GP interpolation `x(τ) = Λ xᵢ + Ψ xᵢ₊₁`: `[J Λ, J Ψ]`.

use factorgraph::{Error as GraphError, Factor, Key, NoiseModel, Residual1, Values};
use gp::Interpolator;
use nalgebra::{SMatrix, Vector4};

use crate::dynamic::{DynamicObstacle, RiskField};
use crate::obstacle::{ShipBody, StaticObstacle};

/// One evaluation time of an interval: the support state itself or a GP-interpolated state, with
/// the risk fields of every target at that time.
#[derive(Debug, Clone, Copy)]
pub struct IntervalPoint<'a> {
    /// `None` at the support state `xᵢ`, else the interpolation to `τ`.
    pub interpolator: Option<Interpolator<4>>,
    /// One field per target at this point's time.
    pub fields: &'a [RiskField],
}

/// A one-row residual of one state `[x, y, vx, vy]`, as stacked by [`IntervalFactor`].
pub type PointResidual = Box<dyn Residual1<1, 4, V1 = Vector4<f64>>>;

/// The rows of one point of an interval: `None` for the support state `xᵢ` or its interpolator, and
/// each residual with its sigma.
pub type PointRows = (Option<Interpolator<4>>, Vec<(PointResidual, f64)>);

/// Stacked one-row residuals at the support state and the interpolated states of one interval,
/// each row with its own sigma.
///
/// ```
/// use std::sync::Arc;
/// use factorgraph::{Factor, Values, X};
/// use nalgebra::{Vector2, Vector4};
/// use planning::interval::{IntervalFactor, IntervalPoint};
/// use planning::map::{OccupancyGrid, Shape};
/// use planning::sdf::SignedDistanceField;
/// let island = Shape::Circle { centre: Vector2::new(10.0, 10.0), radius: 3.0 };
/// let sdf = Arc::new(SignedDistanceField::from_grid(&OccupancyGrid::from_shapes(Vector2::zeros(), 1.0, 20, 20, &[island])?));
/// let point = IntervalPoint { interpolator: None, fields: &[] };
/// let f = IntervalFactor::obstacles(vec![X(0)], &[point], sdf, &Default::default(), 2.0, 0.1, 0.5)?;
/// let mut values = Values::new();
/// values.insert(X(0), Vector4::new(10.0, 14.0, 1.0, 0.0))?;
/// let mut e = [0.0];
/// f.evaluate(&values, &mut e, None)?;
/// assert!(e[0] > 0.0); // 1 m from the shore, inside the 2 m safety distance
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct IntervalFactor {
    keys: Vec<Key>,
    noise: NoiseModel,
    /// Per point: its interpolator and the end of its rows in `rows`.
    points: Vec<(Option<Interpolator<4>>, usize)>,
    rows: Vec<Row>,
}

/// One row: the planner's own residuals held unboxed (no allocation per row, no virtual call),
/// any other residual boxed.
enum Row {
    Static(StaticObstacle),
    Dynamic(DynamicObstacle),
    Custom(PointResidual),
}

impl Row {
    #[inline]
    fn residual(&self, x: &Vector4<f64>, j: Option<&mut SMatrix<f64, 1, 4>>) -> f64 {
        match self {
            Row::Static(r) => r.residual(x, j)[0],
            Row::Dynamic(r) => r.residual(x, j)[0],
            Row::Custom(r) => r.residual(x, j)[0],
        }
    }
}

impl IntervalFactor {
    /// The factor on `keys` (`[xᵢ]` when every point is the support state, else `[xᵢ, xᵢ₊₁]`) of
    /// the given rows at each point: `(interpolator or None for xᵢ, [(residual, sigma)])`.
    pub fn new(keys: Vec<Key>, points: Vec<PointRows>) -> Result<IntervalFactor, GraphError> {
        let total: usize = points.iter().map(|p| p.1.len()).sum();
        let (mut rows, mut sigmas, mut ends) =
            (Vec::with_capacity(total), Vec::with_capacity(total), Vec::with_capacity(points.len()));
        for (interp, point_rows) in points {
            for (r, sigma) in point_rows {
                rows.push(Row::Custom(r));
                sigmas.push(sigma);
            }
            ends.push((interp, rows.len()));
        }
        IntervalFactor::from_flat(keys, ends, rows, &sigmas)
    }

    /// The planner's obstacle rows: at each point one static row per hull circle (safety distance
    /// `epsilon`, sigma `obstacle_sigma`), then one dynamic row per field and circle (sigma
    /// `dynamic_sigma`).
    pub fn obstacles(
        keys: Vec<Key>,
        points: &[IntervalPoint],
        sdf: std::sync::Arc<crate::sdf::SignedDistanceField>,
        body: &ShipBody,
        epsilon: f64,
        obstacle_sigma: f64,
        dynamic_sigma: f64,
    ) -> Result<IntervalFactor, GraphError> {
        // built flat (no vector of rows per point): a plan makes some 20 of these per solve
        let per_point = |p: &IntervalPoint| body.circles.len() * (1 + p.fields.len());
        let total: usize = points.iter().map(per_point).sum();
        let (mut rows, mut sigmas, mut ends) =
            (Vec::with_capacity(total), Vec::with_capacity(total), Vec::with_capacity(points.len()));
        for p in points {
            for c in &body.circles {
                rows.push(Row::Static(StaticObstacle::new(sdf.clone(), *c, epsilon)));
                sigmas.push(obstacle_sigma);
            }
            for field in p.fields {
                for c in &body.circles {
                    rows.push(Row::Dynamic(DynamicObstacle::new(*field, *c)));
                    sigmas.push(dynamic_sigma);
                }
            }
            ends.push((p.interpolator, rows.len()));
        }
        IntervalFactor::from_flat(keys, ends, rows, &sigmas)
    }

    /// The factor of `rows` (with their `sigmas`), each point given by its interpolator and the end
    /// of its rows; checks that `keys` has the one or two states the points need.
    fn from_flat(
        keys: Vec<Key>,
        points: Vec<(Option<Interpolator<4>>, usize)>,
        rows: Vec<Row>,
        sigmas: &[f64],
    ) -> Result<IntervalFactor, GraphError> {
        let needs = if points.iter().any(|p| p.0.is_some()) { 2 } else { 1 };
        if keys.len() != needs {
            return Err(GraphError::DimensionMismatch {
                what: "keys of an interval factor".into(),
                expected: needs,
                found: keys.len(),
            });
        }
        Ok(IntervalFactor { keys, noise: NoiseModel::diagonal(sigmas)?, points, rows })
    }
}

impl Factor for IntervalFactor {
    fn keys(&self) -> &[Key] {
        &self.keys
    }

    fn residual_dim(&self) -> usize {
        self.rows.len()
    }

    fn noise_model(&self) -> &NoiseModel {
        &self.noise
    }

    fn evaluate(&self, values: &Values, error: &mut [f64], mut jacobian: Option<&mut [f64]>) -> Result<(), GraphError> {
        let a = *values.get::<Vector4<f64>>(self.keys[0])?;
        let b = match self.keys.get(1) {
            Some(k) => *values.get::<Vector4<f64>>(*k)?,
            None => a,
        };
        let m = self.rows.len();
        let two = self.keys.len() == 2;
        let mut start = 0;
        for (interp, end) in &self.points {
            let x = interp.as_ref().map_or(a, |it| it.interpolate(&a, &b));
            for r in start..*end {
                let mut j = SMatrix::<f64, 1, 4>::zeros();
                error[r] = self.rows[r].residual(&x, jacobian.is_some().then_some(&mut j));
                if let Some(jac) = jacobian.as_deref_mut() {
                    // row r of the column-major m × cols Jacobian: [J Λ, J Ψ] or [J, 0] (an
                    // inactive row, J = 0, skips the products)
                    let (ja, jb) = match interp {
                        Some(it) if j.iter().any(|&v| v != 0.0) => (j * it.lambda, j * it.psi),
                        Some(_) => (j, j),
                        None => (j, SMatrix::zeros()),
                    };
                    for c in 0..4 {
                        jac[c * m + r] = ja[c];
                        if two {
                            jac[(4 + c) * m + r] = jb[c];
                        }
                    }
                }
            }
            start = *end;
        }
        Ok(())
    }

    fn name(&self) -> &'static str {
        "IntervalFactor"
    }
}

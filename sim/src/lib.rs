//! `sim`: not built yet; see the README for the plan.

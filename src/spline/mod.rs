//! Splines, knowing nothing of spinel: tensor-product B-splines for closed patterns and
//! simplex/DMS splines over triangulations for scattered samples.

pub mod bspline;
pub mod dms;
pub mod knots;
pub mod lsq;
pub mod placement;
pub mod simplex;
pub mod tensor;

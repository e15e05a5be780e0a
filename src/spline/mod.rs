//! Splines, knowing nothing of spinel: tensor-product B-splines for closed patterns and
//! simplex/DMS splines over triangulations for scattered samples.

pub mod bspline;
pub mod tensor;

//! What every continuation shares: the pseudo-arclength driver, the acceptance of a step,
//! Newton's method, and the location of a test function's zero.

pub(crate) mod driver;
pub mod newton;
pub mod roots;
pub(crate) mod step;

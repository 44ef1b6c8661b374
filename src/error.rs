//! Error kinds that decide the exit code: bad input (2) against runtime
//! failure (3).

use std::fmt;

/// A problem with what the user gave: a file, a name, a parameter.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BadInput(pub String);

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// True when `e` or anything in its source chain is bad input.
pub fn is_bad_input(e: &(dyn std::error::Error + 'static)) -> bool {
    let mut cur: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(err) = cur {
        if err.is::<BadInput>()
            || err.is::<crate::input::InputError>()
            || err.is::<crate::sampling::PlanError>()
            || err.is::<crate::sampling::settings::KeywordError>()
            || err.is::<crate::sampling::SwitchError>()
            || matches!(
                err.downcast_ref::<crate::driver::DriverError>(),
                Some(crate::driver::DriverError::Unwritable { .. })
            )
        {
            return true;
        }
        cur = err.source();
    }
    false
}

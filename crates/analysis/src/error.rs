//! Errors of the gear analyses: the generic crates' errors kept as sources, and one rule
//! for what is bad input.

use geardyn_cont::ContError;
use geardyn_flow::FlowError;
use geardyn_model::ModelError;
use geardyn_stability::StabilityError;

/// A failure of a gear analysis.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AnalysisError {
    /// A bad case or parameter, or a model failure.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The flow engine failed.
    #[error(transparent)]
    Flow(#[from] FlowError),
    /// Shooting or continuation failed, or an option is out of range.
    #[error(transparent)]
    Cont(#[from] ContError),
    /// A stability map failed, or its axes or options are bad.
    #[error(transparent)]
    Stability(#[from] StabilityError),
}

/// Bad input in a model error: everything but an engine failure.
fn model_bad_input(e: &ModelError) -> bool {
    !matches!(e, ModelError::Flow { .. })
}

impl AnalysisError {
    /// True when the input is at fault (a bad case, parameter, option or axis: exit code
    /// 2 in the CLI), false for a failure of the computation (exit code 1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            AnalysisError::Model(e) => model_bad_input(e),
            AnalysisError::Flow(_) => false,
            AnalysisError::Cont(e) => e.is_bad_input(),
            AnalysisError::Stability(e) => match e {
                StabilityError::Model(m) => model_bad_input(m),
                StabilityError::BadValue { .. }
                | StabilityError::SameParameter { .. }
                | StabilityError::InvalidOption { .. }
                | StabilityError::InvalidRegion { .. }
                | StabilityError::TooFewPoints { .. }
                | StabilityError::TooManyPoints { .. }
                | StabilityError::ReversedRange { .. }
                | StabilityError::NonFiniteRange { .. } => true,
                _ => false,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_input_and_failures_are_told_apart() {
        let opt = ContError::InvalidOption {
            name: "ds",
            why: "x".into(),
        };
        assert!(AnalysisError::from(opt).is_bad_input());
        let singular = ContError::Singular { param: 1.0 };
        assert!(!AnalysisError::from(singular).is_bad_input());
        let field = ModelError::InvalidField {
            field: "eps".into(),
            value: "-1".into(),
            rule: "must be >= 0".into(),
        };
        assert!(AnalysisError::from(field.clone()).is_bad_input());
        // a model error wrapped by the continuation layer is a failure there
        let wrapped = ContError::model(0.5, field);
        assert!(!AnalysisError::from(wrapped).is_bad_input());
        let same = StabilityError::SameParameter {
            name: "omega".into(),
        };
        assert!(AnalysisError::from(same).is_bad_input());
    }
}

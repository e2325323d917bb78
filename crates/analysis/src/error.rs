//! Errors of the gear analyses: the generic crates' errors kept as sources, engine
//! failures with the point they happened at, sweep points naming the swept parameter,
//! and one rule for what is bad input.

use geardyn_cont::ContError;
use geardyn_flow::FlowError;
use geardyn_model::ModelError;
use geardyn_stability::StabilityError;

/// A failure of a gear analysis; every variant names where it happened.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AnalysisError {
    /// A bad case or parameter, or a model failure.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The flow engine failed.
    #[error(transparent)]
    Flow(#[from] FlowError),
    /// The engine failed on the system at mesh frequency `omega`.
    #[error("solver failure at omega = {omega}: {source}")]
    FlowAt {
        /// Mesh frequency W of the system.
        omega: f64,
        /// The engine's error.
        #[source]
        source: FlowError,
    },
    /// A point of a sweep in parameter `param` failed at `param = value`.
    #[error("sweep in {param}: point {param} = {value}: {source}")]
    SweepPoint {
        /// The swept parameter's name (as given to [`geardyn_model::Params::set`]).
        param: String,
        /// Its value at the failed point.
        value: f64,
        /// Why the point failed.
        #[source]
        source: Box<AnalysisError>,
    },
    /// Shooting or continuation failed, or an option is out of range.
    #[error(transparent)]
    Cont(#[from] ContError),
    /// A value of an axis breaks a parameter rule ([`geardyn_model::Params::with`]).
    #[error(transparent)]
    AxisValue(Box<AxisValueError>),
    /// A stability map failed, or its axes or options are bad.
    #[error(transparent)]
    Stability(#[from] StabilityError),
}

/// A value of an axis that breaks a parameter rule, with the flag the axis came from.
#[derive(Debug, thiserror::Error)]
#[error("{flag}: at {name} = {value}: {source}")]
pub struct AxisValueError {
    /// The flag (or field) the axis came from.
    pub flag: String,
    /// The axis parameter.
    pub name: String,
    /// The value that breaks the rule.
    pub value: f64,
    /// The rule.
    #[source]
    pub source: ModelError,
}

impl AxisValueError {
    /// The error of `name = value` on the axis of `flag`.
    pub fn at(flag: &str, name: &str, value: f64) -> impl FnOnce(ModelError) -> AnalysisError {
        let (flag, name) = (flag.to_string(), name.to_string());
        move |source| {
            AnalysisError::AxisValue(Box::new(AxisValueError {
                flag,
                name,
                value,
                source,
            }))
        }
    }
}

/// The one-line message of an error as the front ends print it: its text, then each
/// cause in the source chain that the text does not already contain (error types that
/// print their source inline would otherwise show it twice).
pub fn chain_message(err: &dyn std::error::Error) -> String {
    let mut msg = err.to_string();
    let mut cause = err.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !msg.contains(&text) {
            msg.push_str(": ");
            msg.push_str(&text);
        }
        cause = c.source();
    }
    msg
}

impl AnalysisError {
    /// `FlowAt` at `omega`: the wrapper of every engine call on one system.
    pub fn flow(omega: f64) -> impl Fn(FlowError) -> Self {
        move |source| Self::FlowAt { omega, source }
    }

    /// True when the input is at fault (a bad case, parameter, option or axis: exit code
    /// 2 in the CLI), false for a failure of the computation (exit code 1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            AnalysisError::Model(e) => e.is_bad_input(),
            AnalysisError::Flow(e) | AnalysisError::FlowAt { source: e, .. } => e.is_bad_input(),
            AnalysisError::SweepPoint { source, .. } => source.is_bad_input(),
            AnalysisError::Cont(e) => e.is_bad_input(),
            AnalysisError::AxisValue(_) => true,
            AnalysisError::Stability(e) => match e {
                StabilityError::System(source) => source
                    .downcast_ref::<ModelError>()
                    .is_some_and(ModelError::is_bad_input),
                StabilityError::BadValue { .. }
                | StabilityError::SameParameter { .. }
                | StabilityError::InvalidOption { .. }
                | StabilityError::InvalidRegion { .. }
                | StabilityError::Axis(_) => true,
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
        let wrapped = ContError::model(0.5, field.clone());
        assert!(!AnalysisError::from(wrapped).is_bad_input());
        let same = StabilityError::SameParameter {
            name: "omega".into(),
        };
        assert!(AnalysisError::from(same).is_bad_input());
        let point = AnalysisError::SweepPoint {
            param: "eps".into(),
            value: 2.0,
            source: Box::new(AnalysisError::from(field)),
        };
        assert!(point.is_bad_input());
        let failed = AnalysisError::flow(0.9)(FlowError::NonFinite { t: 1.0 });
        assert!(!failed.is_bad_input());
    }
}

//! The one error type of the binary: bad input (exit 2) or a failure (exit 1), decided
//! by each library error's own `is_bad_input`, never by downcasting.

use geardyn_analysis::AnalysisError;
use geardyn_cont::ContError;
use geardyn_flow::FlowError;
use geardyn_model::ModelError;
use geardyn_stability::StabilityError;

/// Every error a command can end with.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The input is at fault; the message names the field or flag.
    #[error("{0}")]
    BadInput(String),
    /// The computation failed after the partial output was written.
    #[error("{0}")]
    SolverFailure(String),
    /// A gear analysis failed (stability errors land here too, classified by the
    /// analysis layer's rule).
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// A case or parameter error, or a model failure.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The flow engine failed or an option is bad.
    #[error(transparent)]
    Flow(#[from] FlowError),
    /// Shooting or continuation failed, or an option is bad.
    #[error(transparent)]
    Cont(#[from] ContError),
    /// Reading or writing a file or stdout.
    #[error("{context}")]
    Io {
        /// What was being done, with the path.
        context: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The JSON of an output could not be made.
    #[error("serializing the output")]
    Serialize(#[source] serde_json::Error),
    /// The SVG backend failed.
    #[error("drawing the SVG failed: {0}")]
    Draw(String),
    /// A picture's write failed after its JSON was written.
    #[error("the picture was not written (the JSON was)")]
    Picture(#[source] Box<CliError>),
}

/// A command's result.
pub type CliResult<T> = Result<T, CliError>;

impl From<StabilityError> for CliError {
    fn from(e: StabilityError) -> Self {
        CliError::Analysis(AnalysisError::Stability(e))
    }
}

impl From<serde_json::Error> for CliError {
    fn from(e: serde_json::Error) -> Self {
        CliError::Serialize(e)
    }
}

impl CliError {
    /// An I/O error with what was being done.
    pub fn io(context: impl Into<String>) -> impl FnOnce(std::io::Error) -> Self {
        let context = context.into();
        move |source| CliError::Io { context, source }
    }

    /// True when the input is at fault.
    pub fn is_bad_input(&self) -> bool {
        match self {
            CliError::BadInput(_) => true,
            CliError::Analysis(e) => e.is_bad_input(),
            CliError::Model(e) => e.is_bad_input(),
            CliError::Flow(e) => e.is_bad_input(),
            CliError::Cont(e) => e.is_bad_input(),
            CliError::Picture(e) => e.is_bad_input(),
            CliError::SolverFailure(_)
            | CliError::Io { .. }
            | CliError::Serialize(_)
            | CliError::Draw(_) => false,
        }
    }

    /// Exit code: 2 for bad input, 1 for a failure.
    pub fn exit_code(&self) -> u8 {
        if self.is_bad_input() {
            2
        } else {
            1
        }
    }

    /// The one-line message: the text, then each cause in the source chain that the
    /// text does not already contain (error types that print their source inline would
    /// otherwise show it twice).
    pub fn message(&self) -> String {
        geardyn_analysis::chain_message(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exit_codes_follow_the_libraries_rules() {
        assert_eq!(CliError::BadInput("--x".into()).exit_code(), 2);
        assert_eq!(CliError::SolverFailure("sweep".into()).exit_code(), 1);
        let opt = FlowError::InvalidOption {
            name: "tol",
            why: "x".into(),
        };
        assert_eq!(CliError::from(opt).exit_code(), 2);
        assert_eq!(
            CliError::from(FlowError::NonFinite { t: 1.0 }).exit_code(),
            1
        );
        let same = StabilityError::SameParameter {
            name: "omega".into(),
        };
        assert_eq!(CliError::from(same).exit_code(), 2);
        let field = ModelError::InvalidField {
            field: "eps".into(),
            value: "-1".into(),
            rule: "must be >= 0".into(),
        };
        assert_eq!(CliError::from(field).exit_code(), 2);
        let failed = ModelError::Flow {
            omega: 1.0,
            source: FlowError::NonFinite { t: 0.0 },
        };
        assert_eq!(CliError::from(failed).exit_code(), 1);
        assert_eq!(
            CliError::from(ContError::Singular { param: 1.0 }).exit_code(),
            1
        );
    }

    #[test]
    fn the_message_holds_each_cause_once() {
        let e = CliError::Picture(Box::new(CliError::io("writing x.svg")(
            std::io::Error::other("disk full"),
        )));
        assert_eq!(
            e.message(),
            "the picture was not written (the JSON was): writing x.svg: disk full"
        );
        let m = CliError::from(ModelError::Flow {
            omega: 1.0,
            source: FlowError::NonFinite { t: 0.0 },
        });
        assert_eq!(
            m.message().matches("non-finite").count(),
            1,
            "{}",
            m.message()
        );
    }
}

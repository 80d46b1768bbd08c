//! The coordinator's error type and its one mapping to gRPC status codes.

use crate::spec::SpecError;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A bad job spec; the message names the field.
    #[error("{0}")]
    InvalidSpec(SpecError),
    /// A bad request outside the job spec (e.g. a worker address).
    #[error("{0}")]
    InvalidRequest(String),
    #[error("unknown job id `{}`", shown_id(.0))]
    NotFound(String),
    #[error("job {job_id} has no result yet (state {state})")]
    NotFinished { job_id: String, state: String },
    #[error("internal error: {0}")]
    Internal(String),
}

/// Longest part of a client-given id that a message echoes, bytes.
pub const SHOWN_ID_MAX: usize = 64;

/// An id as error messages show it: whole up to [`SHOWN_ID_MAX`] bytes, else its first bytes
/// (to a character boundary) and its length, so that an unknown id of any size gives a short
/// message (issue #27: a 30 MB id gave a 26 MB error trailer, one over ~8 KB a
/// RESOURCE_EXHAUSTED instead of NOT_FOUND). Control characters are escaped.
pub fn shown_id(id: &str) -> String {
    if id.len() <= SHOWN_ID_MAX {
        return id.escape_debug().to_string();
    }
    let mut end = SHOWN_ID_MAX;
    while !id.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}... ({} bytes)", id[..end].escape_debug(), id.len())
}

impl From<Error> for tonic::Status {
    fn from(e: Error) -> Self {
        let msg = e.to_string();
        match e {
            Error::InvalidSpec(_) | Error::InvalidRequest(_) => {
                tonic::Status::invalid_argument(msg)
            }
            Error::NotFound(_) => tonic::Status::not_found(msg),
            Error::NotFinished { .. } => tonic::Status::failed_precondition(msg),
            Error::Internal(_) => tonic::Status::internal(msg),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An unknown id is echoed whole when short, cut with its length when long (also inside a
    /// multi-byte character), so the message stays bounded.
    #[test]
    fn unknown_ids_are_echoed_within_a_bound() {
        assert_eq!(
            Error::NotFound("no-such-job".into()).to_string(),
            "unknown job id `no-such-job`"
        );
        let long = "x".repeat(30_000_000);
        let m = Error::NotFound(long).to_string();
        assert!(m.len() < 120 && m.ends_with("... (30000000 bytes)`"), "{m}");
        let multi = format!("{}é{}", "a".repeat(63), "b".repeat(100));
        let m = Error::NotFound(multi).to_string();
        assert!(
            m.contains(&format!("`{}... (165 bytes)`", "a".repeat(63))),
            "{m}"
        );
        assert_eq!(shown_id("a\nb"), "a\\nb");
    }
}

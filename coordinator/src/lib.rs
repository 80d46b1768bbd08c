//! # ascent-coordinator
//!
//! Jobs and the archipelago. [`algo`] holds the multi-objective algorithms as pure ask/tell
//! state machines (no I/O, explicit seeded RNG). Around them: the job specification
//! ([`spec`], TOML job files and protobuf: the `ascent-spec` crate, re-exported with its
//! [`limits`]), problems as raw-objective evaluators ([`problem`],
//! shared with the worker), objective expressions ([`objective`]), the worker pool and
//! dispatcher ([`dispatch`]), the job manager ([`jobs`]), run directories ([`rundir`]) and the
//! gRPC service ([`server`]). Problem building is the `ascent-problems` crate (re-exported in
//! [`problem`], [`ascent_problem`] and [`spec`]); tokens, TLS and serving are `ascent-net`.

pub use ascent_moo::algo;
pub mod archipelago;
pub mod ascent_problem;
pub mod checkpoint;
pub mod dispatch;
pub mod error;
pub mod jobs;
pub use ascent_moo::objective;
pub use ascent_spec::limits;
pub mod problem;
pub mod rundir;
pub mod server;
pub use ascent_spec as spec;

/// The transport limits of the coordinator's gRPC server, from its [`limits::Limits`].
pub fn transport(l: &limits::Limits) -> Result<ascent_net::Transport, ascent_net::TransportError> {
    ascent_net::Transport::new(
        l.max_message_bytes,
        l.request_timeout_s,
        l.concurrency_per_connection,
        l.max_concurrent_streams,
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn default_limits_make_a_transport() {
        let d = super::transport(&super::limits::Limits::default()).expect("defaults");
        assert_eq!(d.max_message_bytes, ascent_proto::MAX_MESSAGE_BYTES);
    }
}

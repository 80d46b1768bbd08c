//! Limits and caps of a coordinator: what one job may ask for, how many jobs may run at once,
//! and the transport limits of the gRPC server. Every field is a command-line flag (and an
//! `ASCENT_*` environment variable) of `ascent-coordinator`, with the documented default.
//! `Limits::default()` equals the flags' defaults. The coordinator turns the transport fields
//! into its server's `ascent_net::Transport` (`ascent_coordinator::transport`).

use clap::Args;

/// Caps on jobs and on the server (see docs/reliability.md).
#[derive(Debug, Clone, PartialEq, Args)]
pub struct Limits {
    /// Largest population of one island.
    #[arg(long, default_value_t = 10_000, env = "ASCENT_MAX_POPULATION")]
    pub max_population: u32,
    /// Most islands in one job.
    #[arg(long, default_value_t = 64, env = "ASCENT_MAX_ISLANDS")]
    pub max_islands: u32,
    /// Largest `stop.generations` of a job.
    #[arg(long, default_value_t = 1_000_000, env = "ASCENT_MAX_GENERATIONS")]
    pub max_generations: u32,
    /// Largest evaluation budget of a job: `stop.max_evaluations`, and (islands' populations x
    /// (generations + 1)) when `stop.max_evaluations` is 0.
    #[arg(long, default_value_t = 1_000_000_000, env = "ASCENT_MAX_EVALUATIONS")]
    pub max_evaluations: u64,
    /// Largest decision-vector dimension.
    #[arg(long, default_value_t = 10_000, env = "ASCENT_MAX_DIMENSION")]
    pub max_dimension: u32,
    /// Jobs queued or running at once; more are refused with RESOURCE_EXHAUSTED.
    #[arg(long, default_value_t = 32, env = "ASCENT_MAX_CONCURRENT_JOBS")]
    pub max_concurrent_jobs: u32,
    /// Largest gRPC message, decoded or encoded (bytes); larger requests get OUT_OF_RANGE.
    #[arg(long, default_value_t = ascent_proto::MAX_MESSAGE_BYTES, env = "ASCENT_MAX_MESSAGE_BYTES")]
    pub max_message_bytes: usize,
    /// Largest request the coordinator's service decodes (bytes; at most --max-message-bytes);
    /// larger requests get OUT_OF_RANGE before their body is read. Its requests are job specs
    /// and worker registrations, a few KB to a few hundred KB (bounds of 10,000 dimensions are
    /// 160 KB); large messages (results, batches) are the ones it sends and receives as a
    /// client. A refused 59 MB SubmitJob used to raise its RSS to 1.9 GB (issue #27 item 3).
    #[arg(long, default_value_t = MAX_REQUEST_BYTES, env = "ASCENT_MAX_REQUEST_BYTES")]
    pub max_request_bytes: usize,
    /// Deadline of a unary request (s).
    #[arg(long, default_value_t = 30.0, env = "ASCENT_REQUEST_TIMEOUT_S")]
    pub request_timeout_s: f64,
    /// Requests served at once per connection.
    #[arg(long, default_value_t = 256, env = "ASCENT_CONCURRENCY_PER_CONNECTION")]
    pub concurrency_per_connection: usize,
    /// HTTP/2 streams per connection.
    #[arg(long, default_value_t = 1024, env = "ASCENT_MAX_CONCURRENT_STREAMS")]
    pub max_concurrent_streams: u32,
}

/// Default of `--max-request-bytes`: 8 MiB.
pub const MAX_REQUEST_BYTES: usize = 8 << 20;

impl Limits {
    /// The decoding limit of the coordinator's own service: the smaller of
    /// `--max-request-bytes` and `--max-message-bytes`.
    pub fn request_limit(&self) -> usize {
        self.max_request_bytes.min(self.max_message_bytes)
    }
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_population: 10_000,
            max_islands: 64,
            max_generations: 1_000_000,
            max_evaluations: 1_000_000_000,
            max_dimension: 10_000,
            max_concurrent_jobs: 32,
            max_message_bytes: ascent_proto::MAX_MESSAGE_BYTES,
            max_request_bytes: MAX_REQUEST_BYTES,
            request_timeout_s: 30.0,
            concurrency_per_connection: 256,
            max_concurrent_streams: 1024,
        }
    }
}

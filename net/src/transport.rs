//! [`Transport`]: the message limits, HTTP/2 limits, keepalive, per-request timeout and
//! per-connection concurrency limit of a gRPC server.

use crate::TransportError;
use std::time::Duration;
use tonic::transport::Server;

/// Transport limits of one gRPC server.
#[derive(Debug, Clone, PartialEq)]
pub struct Transport {
    /// Largest message decoded or encoded (bytes); a larger request gets OUT_OF_RANGE.
    pub max_message_bytes: usize,
    /// Deadline of a request until its response starts.
    pub request_timeout: Duration,
    /// Requests served at once per connection.
    pub concurrency_per_connection: usize,
    /// HTTP/2 streams per connection.
    pub max_concurrent_streams: u32,
}

/// HTTP/2 keepalive ping interval of the servers.
pub const KEEPALIVE_INTERVAL: Duration = Duration::from_secs(30);
/// Time to wait for a keepalive ping's answer before closing the connection.
pub const KEEPALIVE_TIMEOUT: Duration = Duration::from_secs(20);
/// Largest header list of a request (bytes): tokens are small, metadata floods are refused.
pub const MAX_HEADER_LIST_BYTES: u32 = 16 * 1024;

impl Transport {
    /// Checks the values (all must be > 0, the timeout finite).
    pub fn new(
        max_message_bytes: usize,
        request_timeout_s: f64,
        concurrency_per_connection: usize,
        max_concurrent_streams: u32,
    ) -> Result<Self, TransportError> {
        let bad = |field, message: String| Err(TransportError::Invalid { field, message });
        if max_message_bytes == 0 {
            return bad("--max-message-bytes", "must be > 0".into());
        }
        if !(request_timeout_s.is_finite() && request_timeout_s > 0.0) {
            return bad(
                "--request-timeout-s",
                format!("must be > 0, got {request_timeout_s}"),
            );
        }
        if concurrency_per_connection == 0 {
            return bad("--concurrency-per-connection", "must be > 0".into());
        }
        if max_concurrent_streams == 0 {
            return bad("--max-concurrent-streams", "must be > 0".into());
        }
        Ok(Self {
            max_message_bytes,
            request_timeout: Duration::from_secs_f64(request_timeout_s),
            concurrency_per_connection,
            max_concurrent_streams,
        })
    }

    /// A server builder with these limits (message limits are set per service).
    pub fn server(&self) -> Server {
        Server::builder()
            .timeout(self.request_timeout)
            .concurrency_limit_per_connection(self.concurrency_per_connection)
            .max_concurrent_streams(self.max_concurrent_streams)
            .http2_keepalive_interval(Some(KEEPALIVE_INTERVAL))
            .http2_keepalive_timeout(Some(KEEPALIVE_TIMEOUT))
            .http2_max_header_list_size(MAX_HEADER_LIST_BYTES)
            .tcp_keepalive(Some(Duration::from_secs(60)))
            .tcp_nodelay(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transport_values_are_checked() {
        assert!(Transport::new(1024, 1.0, 1, 1).is_ok());
        for (m, t, c, s, field) in [
            (0, 1.0, 1, 1, "--max-message-bytes"),
            (1, 0.0, 1, 1, "--request-timeout-s"),
            (1, f64::NAN, 1, 1, "--request-timeout-s"),
            (1, 1.0, 0, 1, "--concurrency-per-connection"),
            (1, 1.0, 1, 0, "--max-concurrent-streams"),
        ] {
            let e = Transport::new(m, t, c, s).expect_err(field).to_string();
            assert!(e.starts_with(field), "{e}");
        }
    }
}

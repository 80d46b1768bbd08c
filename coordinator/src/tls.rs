//! TLS (rustls through tonic's `tls-ring` feature) and the transport limits of the gRPC
//! servers, shared by the coordinator and the worker (docs/deploy.md, "Tokens and TLS").
//!
//! TLS is server-only with `--tls-cert`/`--tls-key`, mutual with `--tls-client-ca` as well.
//! Callers verify the server against `--tls-ca` and, for mutual TLS, present a client
//! certificate. [`Transport`] sets the message limits, HTTP/2 limits, keepalive, the
//! per-request timeout and the per-connection concurrency limit of a server. [`base_routes`],
//! [`serve`] and [`spawn_plain_health`] are the serving set-up both binaries share: health and
//! reflection next to the binary's own service, the auth layer, TLS and the plaintext probe port.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::Duration;
use tonic::service::Routes;
use tonic::transport::{Certificate, ClientTlsConfig, Identity, Server, ServerTlsConfig};

/// Errors of the TLS and transport settings.
#[derive(Debug, thiserror::Error)]
pub enum TransportError {
    #[error("cannot read {what} {path}: {message}")]
    Read {
        what: &'static str,
        path: PathBuf,
        message: String,
    },
    #[error("{field}: {message}")]
    Invalid {
        field: &'static str,
        message: String,
    },
}

fn read(path: &Path, what: &'static str) -> Result<Vec<u8>, TransportError> {
    std::fs::read(path).map_err(|e| TransportError::Read {
        what,
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

fn read_pem(path: &Path, what: &'static str) -> Result<Vec<u8>, TransportError> {
    let bytes = read(path, what)?;
    if !bytes.windows(11).any(|w| w == b"-----BEGIN ") {
        return Err(TransportError::Invalid {
            field: what,
            message: format!("{} is not a PEM file", path.display()),
        });
    }
    Ok(bytes)
}

/// Server TLS flags (coordinator and worker).
#[derive(Debug, Clone, Default, PartialEq, clap::Args)]
pub struct ServerTlsArgs {
    /// Server certificate chain (PEM). Turns TLS on; needs --tls-key.
    #[arg(long, value_name = "PATH", requires = "tls_key")]
    pub tls_cert: Option<PathBuf>,
    /// Private key of --tls-cert (PEM).
    #[arg(long, value_name = "PATH", requires = "tls_cert")]
    pub tls_key: Option<PathBuf>,
    /// CA certificate (PEM) of client certificates: mutual TLS, callers without a certificate
    /// signed by it are refused.
    #[arg(long, value_name = "PATH", requires = "tls_cert")]
    pub tls_client_ca: Option<PathBuf>,
    /// Also serve grpc.health.v1 in plaintext on ADDR (for Kubernetes probes when TLS is on).
    #[arg(long, value_name = "ADDR", env = "ASCENT_HEALTH_LISTEN")]
    pub health_listen: Option<SocketAddr>,
}

impl ServerTlsArgs {
    /// The tonic server TLS configuration; `None` without `--tls-cert`.
    pub fn config(&self) -> Result<Option<ServerTlsConfig>, TransportError> {
        let (Some(cert), Some(key)) = (&self.tls_cert, &self.tls_key) else {
            return Ok(None);
        };
        let identity =
            Identity::from_pem(read_pem(cert, "--tls-cert")?, read_pem(key, "--tls-key")?);
        let mut c = ServerTlsConfig::new()
            .identity(identity)
            .timeout(Duration::from_secs(10));
        if let Some(ca) = &self.tls_client_ca {
            c = c.client_ca_root(Certificate::from_pem(read_pem(ca, "--tls-client-ca")?));
        }
        Ok(Some(c))
    }

    /// Mutual TLS (every caller holds a certificate signed by `--tls-client-ca`).
    pub fn mutual(&self) -> bool {
        self.tls_cert.is_some() && self.tls_client_ca.is_some()
    }
}

/// Client TLS settings: `ca` verifies the server; `cert` + `key` are the client certificate for
/// mutual TLS. `None` when no file is given (plaintext `http://`).
pub fn client_tls(
    ca: Option<&Path>,
    cert: Option<&Path>,
    key: Option<&Path>,
) -> Result<Option<ClientTlsConfig>, TransportError> {
    if ca.is_none() && cert.is_none() && key.is_none() {
        return Ok(None);
    }
    let mut c = ClientTlsConfig::new().timeout(Duration::from_secs(10));
    match ca {
        Some(ca) => c = c.ca_certificate(Certificate::from_pem(read_pem(ca, "--tls-ca")?)),
        None => {
            return Err(TransportError::Invalid {
                field: "--tls-ca",
                message:
                    "is needed to verify the server (a client certificate alone is not enough)"
                        .into(),
            })
        }
    }
    match (cert, key) {
        (Some(cert), Some(key)) => {
            c = c.identity(Identity::from_pem(
                read_pem(cert, "client certificate")?,
                read_pem(key, "client key")?,
            ))
        }
        (None, None) => {}
        _ => {
            return Err(TransportError::Invalid {
                field: "client certificate",
                message: "the certificate and its key go together".into(),
            })
        }
    }
    Ok(Some(c))
}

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

    /// From the coordinator's limits.
    pub fn from_limits(l: &crate::limits::Limits) -> Result<Self, TransportError> {
        Self::new(
            l.max_message_bytes,
            l.request_timeout_s,
            l.concurrency_per_connection,
            l.max_concurrent_streams,
        )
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

/// The incoming connections of `listener`, with TCP_NODELAY.
fn incoming(listener: tokio::net::TcpListener) -> tonic::transport::server::TcpIncoming {
    tonic::transport::server::TcpIncoming::from(listener).with_nodelay(Some(true))
}

/// The services every Ascent server carries besides its own: grpc.health.v1 (`health`) and
/// server reflection v1 and v1alpha, each with the message limits of `transport`. The caller adds
/// its own service (with the same limits) and hands the routes to [`serve`].
pub fn base_routes(
    health: tonic_health::pb::health_server::HealthServer<
        impl tonic_health::pb::health_server::Health,
    >,
    transport: &Transport,
) -> Result<Routes, tonic_reflection::server::Error> {
    let n = transport.max_message_bytes;
    let (refl_v1, refl_v1alpha) = crate::server::reflection_services()?;
    Ok(Routes::new(
        health
            .max_decoding_message_size(n)
            .max_encoding_message_size(n),
    )
    .add_service(
        refl_v1
            .max_decoding_message_size(n)
            .max_encoding_message_size(n),
    )
    .add_service(
        refl_v1alpha
            .max_decoding_message_size(n)
            .max_encoding_message_size(n),
    ))
}

/// Serves `routes` on `listener` behind `auth`, with the limits of `transport` and TLS when `tls`
/// is given, until `shutdown` resolves (the main port of the coordinator and of the worker).
pub async fn serve(
    transport: &Transport,
    tls: Option<ServerTlsConfig>,
    auth: crate::auth::AuthLayer,
    routes: Routes,
    listener: tokio::net::TcpListener,
    shutdown: impl std::future::Future<Output = ()>,
) -> Result<(), tonic::transport::Error> {
    let mut server = transport.server();
    if let Some(tls) = tls {
        server = server.tls_config(tls)?;
    }
    server
        .layer(auth)
        .add_routes(routes)
        .serve_with_incoming_shutdown(incoming(listener), shutdown)
        .await
}

/// With `--health-listen`: binds that address and serves grpc.health.v1 there in plaintext in a
/// background task until SIGTERM/SIGINT, logging the address and, with `print_address`, printing
/// `health on ADDR` on stdout. Without it, does nothing.
pub async fn spawn_plain_health<H: tonic_health::pb::health_server::Health>(
    args: &ServerTlsArgs,
    health: tonic_health::pb::health_server::HealthServer<H>,
    transport: &Transport,
    print_address: bool,
) -> std::io::Result<()> {
    let Some(h) = args.health_listen else {
        return Ok(());
    };
    let hl = tokio::net::TcpListener::bind(h).await?;
    let haddr = hl.local_addr()?;
    tracing::info!(addr = %haddr, "plaintext health listening");
    if print_address {
        // A reader that stopped after `listening on` must not make this write fail.
        use std::io::Write;
        let _ = writeln!(std::io::stdout(), "health on {haddr}");
    }
    let t = transport.clone();
    tokio::spawn(async move {
        if let Err(e) = serve_plain_health(hl, health, t, crate::server::shutdown_signal()).await {
            tracing::error!("plaintext health server: {e}");
        }
    });
    Ok(())
}

/// Serves grpc.health.v1 (only) in plaintext on `listener` until `shutdown`: the probe port when
/// the main port uses TLS.
pub async fn serve_plain_health(
    listener: tokio::net::TcpListener,
    health: tonic_health::pb::health_server::HealthServer<
        impl tonic_health::pb::health_server::Health,
    >,
    transport: Transport,
    shutdown: impl std::future::Future<Output = ()>,
) -> Result<(), tonic::transport::Error> {
    transport
        .server()
        .add_service(
            health
                .max_decoding_message_size(transport.max_message_bytes)
                .max_encoding_message_size(transport.max_message_bytes),
        )
        .serve_with_incoming_shutdown(incoming(listener), shutdown)
        .await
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
        let d = Transport::from_limits(&crate::limits::Limits::default()).expect("defaults");
        assert_eq!(d.max_message_bytes, ascent_proto::MAX_MESSAGE_BYTES);
    }

    #[test]
    fn client_tls_needs_a_ca_and_whole_identities() {
        assert!(client_tls(None, None, None).expect("plain").is_none());
        let e = client_tls(None, Some(Path::new("c.pem")), Some(Path::new("k.pem")))
            .expect_err("no ca")
            .to_string();
        assert!(e.contains("--tls-ca"), "{e}");
        let e = client_tls(Some(Path::new("/nonexistent/ca.pem")), None, None)
            .expect_err("missing file")
            .to_string();
        assert!(e.contains("/nonexistent/ca.pem"), "{e}");
    }
}

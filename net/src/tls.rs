//! TLS (rustls through tonic's `tls-ring` feature), shared by the coordinator, the worker and the
//! CLI (docs/deploy.md, "Tokens and TLS").
//!
//! TLS is server-only with `--tls-cert`/`--tls-key` ([`ServerTlsArgs`]), mutual with
//! `--tls-client-ca` as well. Callers verify the server against `--tls-ca` and, for mutual TLS,
//! present a client certificate ([`client_tls`]).

use crate::TransportError;
use std::net::SocketAddr;
use std::path::Path;
use std::path::PathBuf;
use std::time::Duration;
use tonic::transport::{Certificate, ClientTlsConfig, Identity, ServerTlsConfig};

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

#[cfg(test)]
mod tests {
    use super::*;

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

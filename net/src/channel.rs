//! The calling side: [`AuthChannel`], a tonic `Channel` that carries a bearer token, and
//! [`Outbound`], how a caller reaches a server (token and TLS), handed explicitly to whoever makes
//! the channels (the coordinator's worker pool: `--worker-token-file`, `--worker-tls-ca`).

use crate::auth::{Token, AUTH_HEADER};
use std::task::{Context, Poll};
use tonic::body::Body;
use tonic::codegen::http::{self, HeaderValue};

/// A tonic `Channel` that adds `authorization: Bearer <token>` to every request (nothing
/// without a token). Use it in place of `Channel` in a generated client.
#[derive(Clone, Debug)]
pub struct AuthChannel {
    inner: tonic::transport::Channel,
    header: Option<HeaderValue>,
}

impl AuthChannel {
    pub fn new(inner: tonic::transport::Channel, token: Option<&Token>) -> Self {
        Self {
            inner,
            header: token.map(|t| {
                let mut h = t.header_value();
                h.set_sensitive(true);
                h
            }),
        }
    }
}

impl tower::Service<http::Request<Body>> for AuthChannel {
    type Response = http::Response<Body>;
    type Error = tonic::transport::Error;
    type Future = tonic::transport::channel::ResponseFuture;

    fn poll_ready(&mut self, cx: &mut Context<'_>) -> Poll<Result<(), Self::Error>> {
        tower::Service::poll_ready(&mut self.inner, cx)
    }

    fn call(&mut self, mut req: http::Request<Body>) -> Self::Future {
        if let Some(h) = &self.header {
            req.headers_mut().insert(AUTH_HEADER, h.clone());
        }
        tower::Service::call(&mut self.inner, req)
    }
}

/// How a caller reaches servers: the token it sends and the TLS settings for `https://` URLs.
/// The default is no token and no TLS.
#[derive(Debug, Clone, Default)]
pub struct Outbound {
    pub token: Option<Token>,
    pub tls: Option<tonic::transport::ClientTlsConfig>,
}

impl Outbound {
    /// Applies the TLS settings to an endpoint whose URL is `https://`.
    pub fn endpoint(
        &self,
        ep: tonic::transport::Endpoint,
    ) -> Result<tonic::transport::Endpoint, tonic::transport::Error> {
        match &self.tls {
            Some(tls) if ep.uri().scheme_str() == Some("https") => ep.tls_config(tls.clone()),
            _ => Ok(ep),
        }
    }

    /// Wraps a channel with the token (if any).
    pub fn channel(&self, ch: tonic::transport::Channel) -> AuthChannel {
        AuthChannel::new(ch, self.token.as_ref())
    }
}

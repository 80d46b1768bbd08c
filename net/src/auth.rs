//! Authentication of gRPC calls with bearer tokens (docs/deploy.md, "Tokens and TLS").
//!
//! There are two tokens: the *client* token (jobs and the read-only views) and the *worker*
//! token (a worker registering and renewing its lease, and the coordinator calling a worker's
//! `Evaluator`). Tokens are read from a file or the environment, never from a command-line
//! value ([`load_token`]). The server checks them in a tower layer ([`AuthLayer`]) that only
//! looks at the HTTP/2 path and the `authorization: Bearer <token>` header, so a request is
//! refused before its body is decoded. The comparison is constant-time over SHA-256 digests
//! (neither the content nor the length of a token leaks through timing). Health
//! (`grpc.health.v1`) never needs a token.
//!
//! On the calling side, [`crate::channel::AuthChannel`] wraps a tonic `Channel` and adds the
//! header to every request; without a token it adds nothing.

use sha2::{Digest, Sha256};
use std::future::Future;
use std::path::{Path, PathBuf};
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};
use subtle::ConstantTimeEq;
use tonic::body::Body;
use tonic::codegen::http::{self, HeaderValue};
use tonic::Status;

/// The header that carries a token.
pub const AUTH_HEADER: &str = "authorization";

/// Shortest token accepted (characters).
pub const MIN_TOKEN_CHARS: usize = 16;

/// Errors of loading a token.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum AuthError {
    #[error("cannot read the token file {path}: {message}")]
    Read { path: PathBuf, message: String },
    #[error("{source_name}: the token is empty")]
    Empty { source_name: String },
    #[error(
        "{source_name}: the token has {chars} characters; at least {MIN_TOKEN_CHARS} are needed"
    )]
    TooShort { source_name: String, chars: usize },
    #[error("{source_name}: the token may only hold visible ASCII characters (no spaces)")]
    BadCharacter { source_name: String },
}

/// A bearer token. Its `Debug` never shows the value.
#[derive(Clone)]
pub struct Token {
    value: Arc<str>,
    digest: [u8; 32],
}

impl std::fmt::Debug for Token {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Token(<redacted>)")
    }
}

impl Token {
    /// Checks and wraps a token value (surrounding whitespace, e.g. a file's final newline, is
    /// removed). `source_name` names where it came from, for the error message.
    pub fn new(value: &str, source_name: &str) -> Result<Self, AuthError> {
        let v = value.trim();
        if v.is_empty() {
            return Err(AuthError::Empty {
                source_name: source_name.into(),
            });
        }
        if !v.bytes().all(|b| b.is_ascii_graphic()) {
            return Err(AuthError::BadCharacter {
                source_name: source_name.into(),
            });
        }
        let chars = v.chars().count();
        if chars < MIN_TOKEN_CHARS {
            return Err(AuthError::TooShort {
                source_name: source_name.into(),
                chars,
            });
        }
        Ok(Self {
            value: Arc::from(v),
            digest: Sha256::digest(v.as_bytes()).into(),
        })
    }

    /// The token value (to send it).
    pub fn expose(&self) -> &str {
        &self.value
    }

    /// `authorization: Bearer <token>` header value.
    pub fn header_value(&self) -> HeaderValue {
        // Visible ASCII only (checked in `new`), so this cannot fail.
        HeaderValue::from_str(&format!("Bearer {}", self.value))
            .unwrap_or_else(|_| HeaderValue::from_static(""))
    }

    /// Constant-time comparison with a presented token.
    pub fn matches(&self, presented: &[u8]) -> bool {
        ct_eq_digest(&self.digest, presented)
    }
}

/// Constant-time equality of a stored digest and a presented token: the presented token is
/// hashed (SHA-256) and the two 32-byte digests are compared with `subtle`, so the time taken
/// depends neither on where the first difference is nor on the lengths.
pub fn ct_eq_digest(digest: &[u8; 32], presented: &[u8]) -> bool {
    let d: [u8; 32] = Sha256::digest(presented).into();
    bool::from(d.ct_eq(digest))
}

/// Reads a token: from `file` (a `--*-token-file` flag, or its `*_FILE` environment variable,
/// which is what systemd `LoadCredential=` and Kubernetes Secret volumes give), else from the
/// environment variable `env_value` (e.g. `ASCENT_CLIENT_TOKEN`). `Ok(None)`: not configured.
pub fn load_token(file: Option<&Path>, env_value: &str) -> Result<Option<Token>, AuthError> {
    if let Some(path) = file {
        let text = std::fs::read_to_string(path).map_err(|e| AuthError::Read {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        return Token::new(&text, &path.display().to_string()).map(Some);
    }
    match std::env::var(env_value) {
        Ok(v) if !v.trim().is_empty() => Token::new(&v, env_value).map(Some),
        _ => Ok(None),
    }
}

/// Who may call a method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// No token (health).
    Public,
    /// The client token.
    Client,
    /// The worker token.
    Worker,
}

impl Role {
    fn name(self) -> &'static str {
        match self {
            Role::Public => "no",
            Role::Client => "the client",
            Role::Worker => "the worker",
        }
    }
}

/// The method -> role table of the coordinator. `path` is the HTTP/2 path,
/// `/package.Service/Method`. Anything not listed needs the client token.
pub fn coordinator_role(path: &str) -> Role {
    let (service, method) = split_path(path);
    match service {
        "grpc.health.v1.Health" => Role::Public,
        "ascent.v1.Coordinator" => match method {
            "RegisterWorker" | "RenewLease" | "DeregisterWorker" => Role::Worker,
            _ => Role::Client,
        },
        "ascent.v1.Evaluator" => Role::Worker,
        _ => Role::Client,
    }
}

/// The method -> role table of a worker: health is public, everything else (the `Evaluator`,
/// reflection) needs the worker token.
pub fn worker_role(path: &str) -> Role {
    match split_path(path).0 {
        "grpc.health.v1.Health" => Role::Public,
        _ => Role::Worker,
    }
}

fn split_path(path: &str) -> (&str, &str) {
    let p = path.strip_prefix('/').unwrap_or(path);
    p.split_once('/').unwrap_or((p, ""))
}

/// The tokens a server checks. A role whose token is `None` is open (loopback use).
#[derive(Debug, Clone, Default)]
pub struct Tokens {
    pub client: Option<Token>,
    pub worker: Option<Token>,
}

impl Tokens {
    pub fn any(&self) -> bool {
        self.client.is_some() || self.worker.is_some()
    }

    /// The coordinator's token roles must stay apart (issue #27 item 6). The same token for
    /// both roles is refused: a worker could then submit and cancel jobs, and a client
    /// deregister every worker. One token without the other is refused too: the other role's
    /// calls would be open to any process that reaches the coordinator (RegisterWorker and
    /// DeregisterWorker with only the client token). Neither token is allowed on loopback
    /// ([`check_bind`]).
    pub fn check_roles(&self) -> Result<(), String> {
        match (&self.client, &self.worker) {
            (Some(c), Some(w)) if c.digest == w.digest => Err(
                "the client token and the worker token are the same: a worker could submit and \
                 cancel jobs and a client deregister workers; give each role its own token"
                    .into(),
            ),
            (Some(_), None) => Err(
                "only the client token is set: RegisterWorker, RenewLease and DeregisterWorker \
                 would be open to any process that reaches the coordinator; set the worker token \
                 too (--worker-token-file, or ASCENT_WORKER_TOKEN[_FILE])"
                    .into(),
            ),
            (None, Some(_)) => Err(
                "only the worker token is set: SubmitJob, CancelJob and the other client calls \
                 would be open to any process that reaches the coordinator; set the client token \
                 too (--client-token-file, or ASCENT_CLIENT_TOKEN[_FILE])"
                    .into(),
            ),
            _ => Ok(()),
        }
    }

    fn token(&self, role: Role) -> Option<&Token> {
        match role {
            Role::Public => None,
            Role::Client => self.client.as_ref(),
            Role::Worker => self.worker.as_ref(),
        }
    }

    /// Checks a call to `path` (role from `table`) with the `authorization` header `header`.
    pub fn check(
        &self,
        table: fn(&str) -> Role,
        path: &str,
        header: Option<&[u8]>,
    ) -> Result<(), Status> {
        let role = table(path);
        let Some(needed) = self.token(role) else {
            return Ok(());
        };
        let method = path.strip_prefix('/').unwrap_or(path);
        let Some(h) = header else {
            return Err(Status::unauthenticated(format!(
                "missing `authorization: Bearer <token>` header: {method} needs {} token",
                role.name()
            )));
        };
        let presented = strip_bearer(h).ok_or_else(|| {
            Status::unauthenticated(format!(
                "the `authorization` header must be `Bearer <token>`: {method} needs {} token",
                role.name()
            ))
        })?;
        if needed.matches(presented) {
            return Ok(());
        }
        let other = match role {
            Role::Client => Role::Worker,
            _ => Role::Client,
        };
        if self.token(other).is_some_and(|t| t.matches(presented)) {
            return Err(Status::permission_denied(format!(
                "{} token may not call {method}: it needs {} token",
                capitalise(other.name()),
                role.name()
            )));
        }
        Err(Status::unauthenticated(format!(
            "invalid token in the `authorization` header: {method} needs {} token",
            role.name()
        )))
    }
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

fn strip_bearer(h: &[u8]) -> Option<&[u8]> {
    if h.len() > 7 && h[..7].eq_ignore_ascii_case(b"bearer ") {
        let t = &h[7..];
        let start = t.iter().position(|b| *b != b' ')?;
        Some(&t[start..])
    } else {
        None
    }
}

/// Tower layer that checks tokens before a request reaches its service.
#[derive(Clone)]
pub struct AuthLayer {
    tokens: Arc<Tokens>,
    table: fn(&str) -> Role,
}

impl AuthLayer {
    /// The coordinator's layer ([`coordinator_role`]).
    pub fn coordinator(tokens: Tokens) -> Self {
        Self {
            tokens: Arc::new(tokens),
            table: coordinator_role,
        }
    }

    /// A worker's layer ([`worker_role`]): checks the worker token.
    pub fn worker(worker_token: Option<Token>) -> Self {
        Self {
            tokens: Arc::new(Tokens {
                client: None,
                worker: worker_token,
            }),
            table: worker_role,
        }
    }
}

impl<S> tower::Layer<S> for AuthLayer {
    type Service = AuthService<S>;
    fn layer(&self, inner: S) -> Self::Service {
        AuthService {
            inner,
            layer: self.clone(),
        }
    }
}

/// The service of [`AuthLayer`].
#[derive(Clone)]
pub struct AuthService<S> {
    inner: S,
    layer: AuthLayer,
}

type BoxFuture<T, E> = Pin<Box<dyn Future<Output = Result<T, E>> + Send + 'static>>;

impl<S, B> tower::Service<http::Request<B>> for AuthService<S>
where
    S: tower::Service<http::Request<B>, Response = http::Response<Body>>,
    S::Future: Send + 'static,
{
    type Response = http::Response<Body>;
    type Error = S::Error;
    type Future = BoxFuture<Self::Response, Self::Error>;

    fn poll_ready(&mut self, cx: &mut Context<'_>) -> Poll<Result<(), Self::Error>> {
        self.inner.poll_ready(cx)
    }

    fn call(&mut self, req: http::Request<B>) -> Self::Future {
        let verdict = if self.layer.tokens.any() {
            let header = req.headers().get(AUTH_HEADER).map(|v| v.as_bytes());
            self.layer
                .tokens
                .check(self.layer.table, req.uri().path(), header)
        } else {
            Ok(())
        };
        match verdict {
            Ok(()) => Box::pin(self.inner.call(req)),
            Err(status) => {
                tracing::debug!(path = req.uri().path(), code = ?status.code(), "request refused");
                Box::pin(async move { Ok(status.into_http::<Body>()) })
            }
        }
    }
}

/// Refuses a non-loopback listen address unless authentication is configured. `needs` names
/// what would configure it, for the message.
pub fn check_bind(
    addr: std::net::SocketAddr,
    authenticated: bool,
    needs: &str,
) -> Result<(), String> {
    if addr.ip().is_loopback() || authenticated {
        return Ok(());
    }
    Err(format!(
        "refusing to listen on {addr} without authentication: a non-loopback address needs {needs}; \
         listen on 127.0.0.1 for local use"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLIENT: &str = "client-token-0123456789abcdef";
    const WORKER: &str = "worker-token-0123456789abcdef";

    /// Token roles stay apart: one token for both roles, or one role's token alone, is
    /// refused naming the problem; two tokens or none are accepted.
    #[test]
    fn token_roles_stay_apart() {
        let t = |v: &str| Some(Token::new(v, "test").expect("token"));
        assert!(tokens().check_roles().is_ok());
        assert!(Tokens::default().check_roles().is_ok());
        let same = Tokens {
            client: t(CLIENT),
            worker: t(&format!("{CLIENT}\n")),
        };
        assert!(same.check_roles().unwrap_err().contains("are the same"));
        let client_only = Tokens {
            client: t(CLIENT),
            worker: None,
        };
        assert!(client_only
            .check_roles()
            .unwrap_err()
            .contains("DeregisterWorker"));
        let worker_only = Tokens {
            client: None,
            worker: t(WORKER),
        };
        assert!(worker_only.check_roles().unwrap_err().contains("SubmitJob"));
    }

    fn tokens() -> Tokens {
        Tokens {
            client: Some(Token::new(CLIENT, "test").expect("client")),
            worker: Some(Token::new(WORKER, "test").expect("worker")),
        }
    }

    #[test]
    fn constant_time_compare_accepts_only_the_exact_token() {
        let t = Token::new(CLIENT, "test").expect("token");
        assert!(t.matches(CLIENT.as_bytes()));
        // Same length, last byte differs; a prefix; an extension; empty.
        let mut last = CLIENT.as_bytes().to_vec();
        *last.last_mut().expect("non-empty") ^= 1;
        for bad in [
            &last[..],
            &CLIENT.as_bytes()[..CLIENT.len() - 1],
            format!("{CLIENT}x").as_bytes(),
            b"",
        ] {
            assert!(!t.matches(bad), "{:?}", String::from_utf8_lossy(bad));
        }
        // A file's trailing newline is not part of the token.
        assert!(Token::new(&format!("{CLIENT}\n"), "f")
            .expect("t")
            .matches(CLIENT.as_bytes()));
    }

    #[test]
    fn bad_tokens_are_refused_with_the_source_named() {
        assert_eq!(
            Token::new("  \n", "ASCENT_CLIENT_TOKEN").err(),
            Some(AuthError::Empty {
                source_name: "ASCENT_CLIENT_TOKEN".into()
            })
        );
        assert!(matches!(
            Token::new("short", "x"),
            Err(AuthError::TooShort { chars: 5, .. })
        ));
        assert!(matches!(
            Token::new("has a space in the middle", "x"),
            Err(AuthError::BadCharacter { .. })
        ));
        assert!(!format!("{:?}", Token::new(CLIENT, "x").expect("t")).contains(CLIENT));
    }

    #[test]
    fn non_loopback_bind_needs_authentication() {
        let any: std::net::SocketAddr = "0.0.0.0:50051".parse().expect("addr");
        let lo: std::net::SocketAddr = "127.0.0.1:50051".parse().expect("addr");
        let lo6: std::net::SocketAddr = "[::1]:50051".parse().expect("addr");
        assert!(check_bind(lo, false, "tokens").is_ok());
        assert!(check_bind(lo6, false, "tokens").is_ok());
        assert!(check_bind(any, true, "tokens").is_ok());
        let e = check_bind(any, false, "--client-token-file").expect_err("refused");
        assert!(
            e.contains("0.0.0.0:50051") && e.contains("--client-token-file"),
            "{e}"
        );
    }

    #[test]
    fn method_role_table() {
        // Every ascent.v1.Coordinator method of proto/ascent/v1/ascent.proto.
        for m in [
            "SubmitJob",
            "GetJob",
            "WatchJob",
            "GetResult",
            "CancelJob",
            "ListJobs",
            "ListWorkers",
        ] {
            assert_eq!(
                coordinator_role(&format!("/ascent.v1.Coordinator/{m}")),
                Role::Client,
                "{m}"
            );
        }
        for m in ["RegisterWorker", "RenewLease", "DeregisterWorker"] {
            assert_eq!(
                coordinator_role(&format!("/ascent.v1.Coordinator/{m}")),
                Role::Worker,
                "{m}"
            );
        }
        assert_eq!(
            coordinator_role("/grpc.health.v1.Health/Check"),
            Role::Public
        );
        assert_eq!(
            coordinator_role("/grpc.health.v1.Health/Watch"),
            Role::Public
        );
        assert_eq!(
            coordinator_role("/grpc.reflection.v1.ServerReflection/ServerReflectionInfo"),
            Role::Client
        );
        assert_eq!(coordinator_role("/unknown.Service/X"), Role::Client);
        assert_eq!(coordinator_role("garbage"), Role::Client);
        assert_eq!(
            worker_role("/ascent.v1.Evaluator/EvaluateBatch"),
            Role::Worker
        );
        assert_eq!(
            worker_role("/ascent.v1.Evaluator/DescribeProblem"),
            Role::Worker
        );
        assert_eq!(worker_role("/grpc.health.v1.Health/Check"), Role::Public);
        assert_eq!(
            worker_role("/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo"),
            Role::Worker
        );
    }

    #[test]
    fn check_gives_the_right_codes() {
        let t = tokens();
        let submit = "/ascent.v1.Coordinator/SubmitJob";
        let register = "/ascent.v1.Coordinator/RegisterWorker";
        let bearer = |s: &str| format!("Bearer {s}").into_bytes();
        let code = |path: &str, h: Option<Vec<u8>>| {
            t.check(coordinator_role, path, h.as_deref())
                .err()
                .map(|s| (s.code(), s.message().to_string()))
        };
        assert_eq!(code(submit, Some(bearer(CLIENT))), None);
        assert_eq!(code(register, Some(bearer(WORKER))), None);
        assert_eq!(code("/grpc.health.v1.Health/Check", None), None);
        let (c, m) = code(submit, None).expect("missing");
        assert_eq!(c, tonic::Code::Unauthenticated);
        assert!(m.contains("authorization"), "{m}");
        let (c, m) = code(submit, Some(bearer("wrong-token-0123456789"))).expect("wrong");
        assert_eq!(c, tonic::Code::Unauthenticated);
        assert!(m.contains("authorization"), "{m}");
        let (c, _) = code(submit, Some(CLIENT.as_bytes().to_vec())).expect("no scheme");
        assert_eq!(c, tonic::Code::Unauthenticated);
        let (c, m) = code(submit, Some(bearer(WORKER))).expect("worker on submit");
        assert_eq!(c, tonic::Code::PermissionDenied);
        assert!(m.contains("worker token"), "{m}");
        let (c, _) = code(register, Some(bearer(CLIENT))).expect("client on register");
        assert_eq!(c, tonic::Code::PermissionDenied);
        // `bearer` is case-insensitive (RFC 6750 uses the auth-scheme of RFC 7235).
        assert_eq!(
            code(submit, Some(format!("bearer {CLIENT}").into_bytes())),
            None
        );
        // No tokens configured: everything passes.
        assert!(Tokens::default()
            .check(coordinator_role, submit, None)
            .is_ok());
    }

    #[test]
    fn tokens_load_from_a_file_or_the_environment() {
        let dir = std::env::temp_dir().join(format!("ascent-auth-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let f = dir.join("token");
        std::fs::write(&f, format!("{CLIENT}\n")).expect("write");
        let t = load_token(Some(&f), "ASCENT_AUTH_TEST_UNSET_VARIABLE")
            .expect("load")
            .expect("some");
        assert!(t.matches(CLIENT.as_bytes()));
        assert!(matches!(
            load_token(Some(&dir.join("missing")), "X"),
            Err(AuthError::Read { .. })
        ));
        assert!(load_token(None, "ASCENT_AUTH_TEST_UNSET_VARIABLE")
            .expect("ok")
            .is_none());
        let _ = std::fs::remove_dir_all(&dir);
    }
}

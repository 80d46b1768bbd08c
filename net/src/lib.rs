//! # ascent-net
//!
//! The network side shared by the coordinator, the worker and the CLI, with no global state:
//!
//! - [`auth`]: bearer tokens, their loading and the server-side check ([`AuthLayer`]);
//! - [`channel`]: the calling side ([`AuthChannel`], and [`Outbound`]: token and TLS of a caller);
//! - [`tls`]: server TLS flags ([`ServerTlsArgs`]) and client TLS ([`client_tls`]);
//! - [`transport`]: the limits of a gRPC server ([`Transport`]);
//! - [`serve`]: health, reflection and the serving loop ([`base_routes`], [`serve()`],
//!   [`spawn_plain_health`]);
//! - [`shutdown`]: [`shutdown_signal`] (SIGTERM/SIGINT);
//! - [`address`]: address handling ([`normalise_address`]);
//! - [`cargo`]: nested `cargo build`s of the server binaries ([`cargo::nested_build`]).

pub mod address;
pub mod auth;
pub mod cargo;
pub mod channel;
pub mod error;
pub mod serve;
pub mod shutdown;
pub mod tls;
pub mod transport;

pub use address::normalise_address;
pub use auth::{check_bind, load_token, AuthLayer, Token, Tokens};
pub use channel::{AuthChannel, Outbound};
pub use error::TransportError;
pub use serve::{base_routes, reflection_services, serve, serve_plain_health, spawn_plain_health};
pub use shutdown::shutdown_signal;
pub use tls::{client_tls, ServerTlsArgs};
pub use transport::Transport;

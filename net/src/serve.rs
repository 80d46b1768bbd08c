//! The serving set-up every Ascent server shares: health and reflection next to the binary's own
//! service ([`base_routes`]), the auth layer, TLS and the limits of a [`Transport`] ([`serve`]),
//! and the plaintext probe port ([`spawn_plain_health`]).

use crate::{ServerTlsArgs, Transport};
use tonic::service::Routes;
use tonic::transport::ServerTlsConfig;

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
    let (refl_v1, refl_v1alpha) = reflection_services()?;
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
        if let Err(e) = serve_plain_health(hl, health, t, crate::shutdown::shutdown_signal()).await
        {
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

/// Reflection services (v1 and v1alpha) for `ascent.v1` and health.
pub fn reflection_services() -> Result<
    (
        tonic_reflection::server::v1::ServerReflectionServer<
            impl tonic_reflection::server::v1::ServerReflection,
        >,
        tonic_reflection::server::v1alpha::ServerReflectionServer<
            impl tonic_reflection::server::v1alpha::ServerReflection,
        >,
    ),
    tonic_reflection::server::Error,
> {
    let v1 = tonic_reflection::server::Builder::configure()
        .register_encoded_file_descriptor_set(ascent_proto::FILE_DESCRIPTOR_SET)
        .register_encoded_file_descriptor_set(tonic_health::pb::FILE_DESCRIPTOR_SET)
        .build_v1()?;
    let v1alpha = tonic_reflection::server::Builder::configure()
        .register_encoded_file_descriptor_set(ascent_proto::FILE_DESCRIPTOR_SET)
        .register_encoded_file_descriptor_set(tonic_health::pb::FILE_DESCRIPTOR_SET)
        .build_v1alpha()?;
    Ok((v1, v1alpha))
}

//! Server addresses as users give them.

/// Normalises `host:port` to `http://host:port` (a URL with a scheme is kept as it is).
pub fn normalise_address(address: &str) -> String {
    if address.contains("://") {
        address.to_string()
    } else {
        format!("http://{address}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bare_addresses_get_http() {
        assert_eq!(
            normalise_address("127.0.0.1:50061"),
            "http://127.0.0.1:50061"
        );
        assert_eq!(normalise_address("https://w:1"), "https://w:1");
    }
}

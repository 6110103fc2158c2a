//! One HTTP/1.1 request to a page's server, as the page's script sends
//! it: the status, the reply's head and its body (chunks joined).

use std::io::{Read, Write};
use std::net::TcpStream;

/// `METHOD path` with `body` (JSON, may be empty) to the server at
/// `address` (`HOST:PORT`, or a page's `http://HOST:PORT/`).
pub fn request(address: &str, method: &str, path: &str, body: &str) -> (u16, String, Vec<u8>) {
    let address = address.trim_start_matches("http://").trim_end_matches('/');
    let mut stream = TcpStream::connect(address).expect("the page's server listens");
    write!(
        stream,
        "{method} {path} HTTP/1.1\r\nHost: {address}\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut reply = Vec::new();
    stream.read_to_end(&mut reply).unwrap();
    let split = reply
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("an HTTP reply");
    let head = String::from_utf8_lossy(&reply[..split]).into_owned();
    let status: u16 = head.split_whitespace().nth(1).unwrap().parse().unwrap();
    let mut content = reply[split + 4..].to_vec();
    if head.to_lowercase().contains("transfer-encoding: chunked") {
        content = dechunk(&content);
    }
    (status, head, content)
}

fn dechunk(mut data: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let line = data.windows(2).position(|w| w == b"\r\n").unwrap();
        let size =
            usize::from_str_radix(std::str::from_utf8(&data[..line]).unwrap().trim(), 16).unwrap();
        if size == 0 {
            return out;
        }
        out.extend_from_slice(&data[line + 2..line + 2 + size]);
        data = &data[line + 2 + size + 2..];
    }
}

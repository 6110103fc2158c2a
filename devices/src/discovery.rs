//! Finding the boards among the machine's serial ports.

use serde::Serialize;

use crate::error::DeviceError;

/// A serial port and, for USB adapters, who made it.
#[derive(Debug, Clone, Serialize)]
pub struct PortInfo {
    pub path: String,
    pub kind: &'static str,
    pub vid: Option<u16>,
    pub pid: Option<u16>,
    pub serial_number: Option<String>,
    pub manufacturer: Option<String>,
    pub product: Option<String>,
}

/// Which ports to keep: `None` matches anything.
#[derive(Debug, Clone, Default)]
pub struct PortFilter {
    pub vid: Option<u16>,
    pub pid: Option<u16>,
    pub serial_number: Option<String>,
}

pub fn list_ports(filter: &PortFilter) -> Result<Vec<PortInfo>, DeviceError> {
    let mut out = vec![];
    for p in serialport::available_ports()? {
        let info = match p.port_type {
            serialport::SerialPortType::UsbPort(u) => PortInfo {
                path: p.port_name,
                kind: "usb",
                vid: Some(u.vid),
                pid: Some(u.pid),
                serial_number: u.serial_number,
                manufacturer: u.manufacturer,
                product: u.product,
            },
            other => PortInfo {
                path: p.port_name,
                kind: match other {
                    serialport::SerialPortType::PciPort => "pci",
                    serialport::SerialPortType::BluetoothPort => "bluetooth",
                    _ => "other",
                },
                vid: None,
                pid: None,
                serial_number: None,
                manufacturer: None,
                product: None,
            },
        };
        let keep = filter.vid.is_none_or(|v| info.vid == Some(v))
            && filter.pid.is_none_or(|v| info.pid == Some(v))
            && filter
                .serial_number
                .as_ref()
                .is_none_or(|s| info.serial_number.as_ref() == Some(s));
        if keep {
            out.push(info);
        }
    }
    Ok(out)
}

//! Finding the boards among the machine's serial ports.

use serde::Serialize;

use crate::error::DeviceError;

/// A serial port and, for USB adapters, who made it.
#[derive(Debug, Clone, Serialize)]
pub struct PortInfo {
    /// The device path to open, e.g. `/dev/ttyACM0`.
    pub path: String,
    /// `usb`, `pci`, `bluetooth` or `other`.
    pub kind: &'static str,
    /// USB vendor id; `None` for ports that are not USB.
    pub vid: Option<u16>,
    /// USB product id; `None` for ports that are not USB.
    pub pid: Option<u16>,
    /// The USB adapter's serial number, which tells two identical boards apart.
    pub serial_number: Option<String>,
    /// The USB manufacturer string, if the adapter reports one.
    pub manufacturer: Option<String>,
    /// The USB product string, if the adapter reports one.
    pub product: Option<String>,
}

/// Which ports to keep: `None` matches anything.
#[derive(Debug, Clone, Default)]
pub struct PortFilter {
    /// Keep only USB ports with this vendor id.
    pub vid: Option<u16>,
    /// Keep only USB ports with this product id.
    pub pid: Option<u16>,
    /// Keep only USB ports with this serial number.
    pub serial_number: Option<String>,
}

/// The machine's serial ports that pass `filter`, as the operating system lists them.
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

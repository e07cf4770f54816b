//! An independent reader of the VTK XML files terrane writes (appended
//! raw data): the elements and attributes by `quick-xml`, the blocks by
//! their `u64` byte counts. Shared by the writers' parse-back tests.
#![allow(dead_code)] // each test file uses a part

use std::collections::HashMap;
use std::path::Path;

/// An XML element: its name and attributes.
pub struct Element {
    pub name: String,
    pub attrs: HashMap<String, String>,
}

/// The elements of a VTK XML file and its appended raw data.
pub fn parse_vtk(path: &Path) -> (Vec<Element>, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    let marker = b"<AppendedData encoding=\"raw\">";
    let (head, appended) = match bytes.windows(marker.len()).position(|w| w == marker) {
        Some(i) => {
            let us = i + bytes[i..].iter().position(|&b| b == b'_').unwrap();
            let tail = b"\n  </AppendedData>\n</VTKFile>\n";
            assert!(bytes.ends_with(tail));
            (
                &bytes[..i],
                bytes[us + 1..bytes.len() - tail.len()].to_vec(),
            )
        }
        None => (&bytes[..], Vec::new()),
    };
    let text = std::str::from_utf8(head).unwrap();
    let mut r = quick_xml::Reader::from_str(text);
    let mut out = Vec::new();
    loop {
        match r.read_event().unwrap() {
            quick_xml::events::Event::Start(e) | quick_xml::events::Event::Empty(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                let attrs = e
                    .attributes()
                    .map(|a| {
                        let a = a.unwrap();
                        (
                            String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                            a.unescape_value().unwrap().into_owned(),
                        )
                    })
                    .collect();
                out.push(Element { name, attrs });
            }
            quick_xml::events::Event::Eof => break,
            _ => {}
        }
    }
    (out, appended)
}

/// The named array's block: checks the `u64` byte count against the type.
pub fn block<'a>(els: &[Element], appended: &'a [u8], name: &str) -> (&'a [u8], String, usize) {
    let e = els
        .iter()
        .find(|e| e.name == "DataArray" && e.attrs["Name"] == name)
        .unwrap_or_else(|| panic!("no DataArray {name}"));
    assert_eq!(e.attrs["format"], "appended");
    let off: usize = e.attrs["offset"].parse().unwrap();
    let n = u64::from_le_bytes(appended[off..off + 8].try_into().unwrap()) as usize;
    let ty = e.attrs["type"].clone();
    let size = match ty.as_str() {
        "Float64" | "Int64" => 8,
        "Int32" | "Float32" => 4,
        "UInt8" => 1,
        t => panic!("type {t}"),
    };
    assert_eq!(n % size, 0, "{name}: {n} bytes of {ty}");
    let comps: usize = e.attrs["NumberOfComponents"].parse().unwrap();
    (&appended[off + 8..off + 8 + n], ty, n / size / comps)
}

pub fn i64s(b: &[u8]) -> Vec<i64> {
    b.chunks(8)
        .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}
pub fn i32s(b: &[u8]) -> Vec<i32> {
    b.chunks(4)
        .map(|c| i32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}
pub fn f64s(b: &[u8]) -> Vec<f64> {
    b.chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

pub fn f32s(b: &[u8]) -> Vec<f32> {
    b.chunks(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// The first element called `name`.
pub fn element<'a>(els: &'a [Element], name: &str) -> &'a Element {
    els.iter()
        .find(|e| e.name == name)
        .unwrap_or_else(|| panic!("no element {name}"))
}

//! What the viewer does differently in a browser (wasm32 only): files are
//! downloads and file dialogs, read and written without blocking.

use crate::files::{Inbox, Incoming};
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

fn js_error(e: JsValue) -> String {
    e.as_string()
        .or_else(|| e.dyn_ref::<js_sys::Error>().map(|e| String::from(e.message())))
        .unwrap_or_else(|| format!("{e:?}"))
}

fn document() -> Result<web_sys::Document, String> {
    web_sys::window()
        .and_then(|w| w.document())
        .ok_or_else(|| "no document".to_string())
}

/// Offers `bytes` as a download named `file_name` (the browser saves it).
pub fn download(file_name: &str, mime: &str, bytes: &[u8]) -> Result<(), String> {
    let array = js_sys::Uint8Array::from(bytes);
    let parts = js_sys::Array::of1(&array);
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime);
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options).map_err(js_error)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(js_error)?;
    let a: web_sys::HtmlAnchorElement = document()?
        .create_element("a")
        .map_err(js_error)?
        .dyn_into()
        .map_err(|_| "not an anchor".to_string())?;
    a.set_href(&url);
    a.set_download(file_name);
    a.click();
    // The click has started the download; the URL is no longer needed.
    web_sys::Url::revoke_object_url(&url).map_err(js_error)
}

/// Opens the browser's file dialog for files matching `accept`; their bytes
/// arrive in `inbox` (and `ctx` repaints) once read.
pub fn pick_files(accept: &str, inbox: Inbox, ctx: egui::Context) -> Result<(), String> {
    let input: web_sys::HtmlInputElement = document()?
        .create_element("input")
        .map_err(js_error)?
        .dyn_into()
        .map_err(|_| "not an input".to_string())?;
    input.set_type("file");
    input.set_accept(accept);
    input.set_multiple(true);
    // In the document (hidden) while the dialog is open, so the element
    // outlives the dialog; removed once files are picked.
    let _ = input.style().set_property("display", "none");
    document()?
        .body()
        .ok_or("no body")?
        .append_child(&input)
        .map_err(js_error)?;
    let picked = input.clone();
    let on_change = Closure::once_into_js(move || {
        picked.remove();
        let files: Vec<web_sys::File> = picked
            .files()
            .map(|list| (0..list.length()).filter_map(|i| list.get(i)).collect())
            .unwrap_or_default();
        wasm_bindgen_futures::spawn_local(async move {
            let mut incoming = Incoming::default();
            for file in files {
                let bytes = wasm_bindgen_futures::JsFuture::from(file.array_buffer())
                    .await
                    .map(|buffer| js_sys::Uint8Array::new(&buffer).to_vec())
                    .map_err(js_error);
                incoming.files.push((file.name(), bytes));
            }
            if let Ok(mut inbox) = inbox.lock() {
                inbox.push(incoming);
            }
            ctx.request_repaint();
        });
    });
    input.set_onchange(Some(on_change.unchecked_ref()));
    input.click();
    Ok(())
}

/// Reads the files dropped on the page this frame (a browser reads them
/// only asynchronously) into `inbox`, and asks `ctx` to repaint once done.
pub fn read_dropped(files: Vec<egui::DroppedFileHandle>, inbox: Inbox, ctx: egui::Context) {
    wasm_bindgen_futures::spawn_local(async move {
        let mut incoming = Incoming::default();
        for file in &files {
            let name = file.path().display().to_string();
            incoming.files.push((name, file.bytes_async().await));
        }
        if let Ok(mut inbox) = inbox.lock() {
            inbox.push(incoming);
        }
        ctx.request_repaint();
    });
}

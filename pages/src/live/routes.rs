//! The live page's routes: the page and its script and style, its state
//! for a page opened late, its events, and the cameras' thumbnails.

use std::sync::Arc;

use axum::extract::{Path, State};
use axum::http::{header, StatusCode};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};

use super::LiveFeed;

const PAGE: &str = include_str!("assets/index.html");
const SCRIPT: &str = include_str!("assets/live.js");
const STYLE: &str = include_str!("assets/live.css");

/// `/` the page, `/live.js`, `/live.css`, `/state.json` everything so
/// far, `/events` what comes next, `/camera/K` camera K's latest JPEG.
pub(super) fn router(feed: Arc<LiveFeed>) -> Router {
    Router::new()
        .route("/", get(|| async { Html(PAGE) }))
        .route(
            "/live.js",
            get(|| async {
                (
                    [(header::CONTENT_TYPE, "text/javascript; charset=utf-8")],
                    SCRIPT,
                )
            }),
        )
        .route(
            "/live.css",
            get(|| async { ([(header::CONTENT_TYPE, "text/css; charset=utf-8")], STYLE) }),
        )
        .route(
            "/state.json",
            get(|State(feed): State<Arc<LiveFeed>>| async move { Json(feed.snapshot()) }),
        )
        .route(
            "/events",
            get(|State(feed): State<Arc<LiveFeed>>| async move { feed.events() }),
        )
        .route("/camera/{camera}", get(thumbnail))
        .with_state(feed)
}

async fn thumbnail(State(feed): State<Arc<LiveFeed>>, Path(camera): Path<usize>) -> Response {
    match feed.thumbnail(camera) {
        Some(jpeg) => (
            [
                (header::CONTENT_TYPE, "image/jpeg"),
                (header::CACHE_CONTROL, "no-store"),
            ],
            jpeg,
        )
            .into_response(),
        None => (StatusCode::NOT_FOUND, "no frame of that camera yet").into_response(),
    }
}

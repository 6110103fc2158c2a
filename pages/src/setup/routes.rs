//! The setup page's routes. The page (`/`, `/setup.js`, `/setup.css`)
//! calls, and a test or a script may call alike:
//!
//! | route | what |
//! |---|---|
//! | `GET /api/session` | the manifest's path and its cameras ([`CameraSummary`](super::CameraSummary): size, frames, settings) |
//! | `GET /api/cameras/{index}/blobs?frame=N` | frame N's LEDs and the blobs turned away with why ([`FrameBlobs`](super::FrameBlobs)) |
//! | `GET /api/cameras/{index}/image.jpg?frame=N` | frame N with them drawn, JPEG |
//! | `POST /api/cameras/{index}/settings?frame=N` | new [`DetectorSettings`] (JSON); answers frame N's blobs with them |
//! | `POST /api/cameras/{index}/mask?frame=N` | `{"clear": bool, "shapes": [MaskShape]}` painted on the mask; answers frame N's blobs |
//! | `POST /api/save` | writes the manifest and the masks ([`Saved`](super::Saved)) |
//!
//! The cameras' work (decoding, detection, drawing) runs on tokio's
//! blocking threads, one request at a time (they share the session).

use std::sync::{Arc, Mutex};

use axum::extract::{Path, Query, State};
use axum::http::{header, StatusCode};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use serde::Deserialize;

use super::{DetectorSettings, MaskShape, SetupError, SetupSession};

type Shared = Arc<Mutex<SetupSession>>;

/// The router of the setup page over `session`, for [`crate::PageServer`].
pub fn setup_router(session: SetupSession) -> Router {
    let state: Shared = Arc::new(Mutex::new(session));
    Router::new()
        .route(
            "/",
            get(|| async { Html(include_str!("assets/index.html")) }),
        )
        .route(
            "/setup.js",
            get(|| async {
                (
                    [(header::CONTENT_TYPE, "text/javascript")],
                    include_str!("assets/setup.js"),
                )
            }),
        )
        .route(
            "/setup.css",
            get(|| async {
                (
                    [(header::CONTENT_TYPE, "text/css")],
                    include_str!("assets/setup.css"),
                )
            }),
        )
        .route("/api/session", get(session_summary))
        .route("/api/cameras/{index}/blobs", get(blobs))
        .route("/api/cameras/{index}/image.jpg", get(image))
        .route("/api/cameras/{index}/settings", post(settings))
        .route("/api/cameras/{index}/mask", post(mask))
        .route("/api/save", post(save))
        .with_state(state)
}

/// An error as the page gets it: a status and `{"error": "..."}`.
struct Failure(StatusCode, String);

impl From<SetupError> for Failure {
    fn from(e: SetupError) -> Self {
        let status = match e {
            SetupError::NoCamera { .. } | SetupError::PastTheEnd { .. } => StatusCode::NOT_FOUND,
            SetupError::Settings { .. } => StatusCode::BAD_REQUEST,
            _ => StatusCode::INTERNAL_SERVER_ERROR,
        };
        Failure(status, e.to_string())
    }
}

impl IntoResponse for Failure {
    fn into_response(self) -> Response {
        (self.0, Json(serde_json::json!({ "error": self.1 }))).into_response()
    }
}

/// Runs `work` on the session on a blocking thread.
async fn with_session<T: Send + 'static>(
    state: Shared,
    work: impl FnOnce(&mut SetupSession) -> Result<T, SetupError> + Send + 'static,
) -> Result<T, Failure> {
    tokio::task::spawn_blocking(move || {
        // A request that panicked leaves the session as it was between
        // requests: still usable.
        let mut session = state.lock().unwrap_or_else(|p| p.into_inner());
        work(&mut session)
    })
    .await
    .map_err(|e| Failure(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?
    .map_err(Failure::from)
}

#[derive(Debug, Deserialize)]
struct At {
    #[serde(default)]
    frame: u64,
}

async fn session_summary(State(state): State<Shared>) -> Result<impl IntoResponse, Failure> {
    with_session(state, |s| {
        Ok(Json(serde_json::json!({
            "manifest": s.manifest_path(),
            "cameras": s.cameras(),
        })))
    })
    .await
}

async fn blobs(
    State(state): State<Shared>,
    Path(index): Path<usize>,
    Query(at): Query<At>,
) -> Result<impl IntoResponse, Failure> {
    with_session(state, move |s| s.blobs(index, at.frame).map(Json)).await
}

async fn image(
    State(state): State<Shared>,
    Path(index): Path<usize>,
    Query(at): Query<At>,
) -> Result<impl IntoResponse, Failure> {
    let jpeg = with_session(state, move |s| s.annotated_jpeg(index, at.frame)).await?;
    Ok((
        [
            (header::CONTENT_TYPE, "image/jpeg"),
            (header::CACHE_CONTROL, "no-store"),
        ],
        jpeg,
    ))
}

async fn settings(
    State(state): State<Shared>,
    Path(index): Path<usize>,
    Query(at): Query<At>,
    Json(settings): Json<DetectorSettings>,
) -> Result<impl IntoResponse, Failure> {
    with_session(state, move |s| {
        s.set_settings(index, settings)?;
        s.blobs(index, at.frame).map(Json)
    })
    .await
}

/// A mask edit: `clear` first, then `shapes` painted as ignored.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaskEdit {
    #[serde(default)]
    clear: bool,
    #[serde(default)]
    shapes: Vec<MaskShape>,
}

async fn mask(
    State(state): State<Shared>,
    Path(index): Path<usize>,
    Query(at): Query<At>,
    Json(edit): Json<MaskEdit>,
) -> Result<impl IntoResponse, Failure> {
    with_session(state, move |s| {
        s.paint_mask(index, edit.clear, &edit.shapes)?;
        s.blobs(index, at.frame).map(Json)
    })
    .await
}

async fn save(State(state): State<Shared>) -> Result<impl IntoResponse, Failure> {
    with_session(state, |s| s.save().map(Json)).await
}

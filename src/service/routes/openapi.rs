//! The OpenAPI document as this server serves it (`/openapi.json`): the routes'
//! `utoipa` annotations, completed with what every route may answer (the middleware's
//! and the extractors' problems) and with the parameters' constraints as the handlers
//! enforce them, for this server's configuration (anonymous or with API keys, its page
//! size), so that the document is true to what the server does.

use serde_json::{Map, Value, json};
use utoipa::OpenApi;

use super::ApiDoc;
use crate::service::state::AppState;

const PROBLEM: &str = "application/problem+json";

fn problem(description: &str, retry_after: bool) -> Value {
    let mut r = json!({
        "description": description,
        "content": { PROBLEM: { "schema": { "$ref": "#/components/schemas/ProblemDoc" } } },
    });
    if retry_after {
        r["headers"] = json!({
            "Retry-After": {
                "description": "Seconds to wait before retrying",
                "schema": { "type": "integer", "minimum": 0 },
            }
        });
    }
    r
}

/// Add `status` to `responses` when absent; when present, make sure it is a problem
/// document (and carries Retry-After where the server sends one).
fn ensure(responses: &mut Map<String, Value>, status: &str, description: &str, retry_after: bool) {
    match responses.get_mut(status) {
        None => {
            responses.insert(status.into(), problem(description, retry_after));
        }
        Some(r) => {
            if retry_after && r.get("headers").is_none() {
                r["headers"] = problem("", true)["headers"].clone();
            }
        }
    }
}

/// The parameters' schemas as the handlers check them.
fn constrain(param: &mut Value, state: &AppState) {
    let name = param["name"].as_str().unwrap_or_default().to_string();
    let place = param["in"].as_str().unwrap_or_default().to_string();
    let api = &state.settings.api;
    let schema = match (place.as_str(), name.as_str()) {
        ("path", "id") => json!({ "type": "string", "pattern": "^[0-9a-f]{32}$" }),
        ("query", "cursor") => json!({ "type": "string", "pattern": "^[0-9a-f]{32}$" }),
        ("query", "state") => json!({
            "type": "string",
            "enum": ["queued", "running", "done", "failed", "cancelled"],
        }),
        ("query", "outcome") => json!({ "type": "string", "enum": ["accepted", "rejected"] }),
        ("query", "limit") => json!({
            "type": "integer", "format": "int32", "minimum": 1, "maximum": api.max_page_size,
        }),
        ("query", "wait") => json!({ "type": "integer", "format": "int64", "minimum": 0 }),
        ("query", "focal_px") => json!({ "type": "number", "format": "double", "exclusiveMinimum": 0 }),
        ("query", "client_ref") => json!({ "type": "string", "maxLength": 200 }),
        ("query", "hint_latitude") => {
            json!({ "type": "number", "format": "double", "minimum": -90, "maximum": 90 })
        }
        ("query", "hint_longitude") => {
            json!({ "type": "number", "format": "double", "minimum": -180, "maximum": 180 })
        }
        ("query", "hint_radius_m") => json!({ "type": "number", "format": "double", "exclusiveMinimum": 0 }),
        // 1 to 200 visible ASCII characters (spaces inside).
        ("header", "Idempotency-Key") => json!({
            "type": "string", "minLength": 1, "maxLength": 200, "pattern": "^[!-~]([ -~]*[!-~])?$",
        }),
        _ => return,
    };
    param["schema"] = schema;
}

/// The document this server serves.
pub fn served(state: &AppState) -> Value {
    let mut doc = serde_json::to_value(ApiDoc::openapi()).expect("the OpenAPI document serialises");
    let anonymous = state.auth.anonymous();
    let metrics_admin = state.settings.server.metrics_require_admin;
    let paths = doc["paths"].as_object_mut().expect("paths");
    for (path, item) in paths.iter_mut() {
        let Some(item) = item.as_object_mut() else {
            continue;
        };
        for (method, op) in item.iter_mut() {
            if !["get", "post", "delete", "put", "patch"].contains(&method.as_str()) {
                continue;
            }
            let admin = op["tags"]
                .as_array()
                .is_some_and(|t| t.iter().any(|t| t == "admin"))
                || (path == "/metrics" && metrics_admin);
            let mut path_params = false;
            let mut query_params = false;
            if let Some(params) = op.get_mut("parameters").and_then(Value::as_array_mut) {
                for p in params.iter_mut() {
                    constrain(p, state);
                    match p["in"].as_str() {
                        Some("path") => path_params = true,
                        Some("query") => query_params = true,
                        _ => {}
                    }
                }
            }
            let body = op.get("requestBody").is_some();
            let op = op.as_object_mut().expect("an operation");
            if anonymous || (path == "/metrics" && !metrics_admin) {
                op.remove("security");
            } else if path.starts_with("/v1/") || path == "/metrics" {
                op.insert("security".into(), json!([{ "api_key": [] }]));
            }
            let secured = op.contains_key("security");
            let responses = op
                .entry("responses")
                .or_insert_with(|| json!({}))
                .as_object_mut()
                .expect("responses");
            if path_params {
                ensure(
                    responses,
                    "400",
                    "A path segment that is not UTF-8 (invalid-path) or not an id (invalid-id)",
                    false,
                );
            }
            if query_params {
                ensure(
                    responses,
                    "400",
                    "A query parameter unknown, malformed or out of range (invalid-parameter)",
                    false,
                );
            }
            if secured {
                ensure(responses, "401", "No or bad API key", false);
            } else {
                responses.remove("401");
            }
            if anonymous {
                ensure(
                    responses,
                    "403",
                    "Anonymous mode refuses what a local program would not send: a Host other \
                     than a loopback name, a cross-site Origin or Sec-Fetch-Site, Forwarded or \
                     X-Forwarded-For",
                    false,
                );
            } else if admin {
                ensure(responses, "403", "Not an admin key", false);
            } else {
                responses.remove("403");
            }
            if body {
                ensure(responses, "413", "Body too large", false);
            }
            if path.starts_with("/v1/") {
                ensure(
                    responses,
                    "503",
                    "The database or the data directory cannot be used now \
                     (storage-unavailable), or the request took too long (request-timeout)",
                    true,
                );
                if method != "get" {
                    ensure(
                        responses,
                        "507",
                        "The server's storage is full (insufficient-storage)",
                        true,
                    );
                }
            }
        }
    }
    request_bodies(&mut doc);
    if anonymous && let Some(c) = doc["components"].as_object_mut() {
        c.remove("securitySchemes");
    }
    let mode = if anonymous {
        "This server runs anonymously (no API keys): every local caller is the admin, and no \
         request needs a key."
    } else {
        "Requests need an API key (Authorization: Bearer KEY, or X-Api-Key: KEY)."
    };
    doc["info"]["description"] = Value::String(format!(
        "Localize photographs on 3D models of real places. {mode} Errors are RFC 9457 problem \
         documents (application/problem+json) with a stable code."
    ));
    doc
}

/// The request bodies' schemas, as the handlers read them (utoipa's annotations name
/// the media types only).
fn request_bodies(doc: &mut Value) {
    // An empty body or image is refused (400 empty-image).
    let binary = json!({ "type": "string", "format": "binary", "minLength": 1 });
    if let Some(body) = doc
        .pointer_mut("/paths/~1v1~1localizations/post/requestBody")
        .and_then(Value::as_object_mut)
    {
        body.insert("required".into(), Value::Bool(true));
        if let Some(content) = body.get_mut("content").and_then(Value::as_object_mut) {
            for (media_type, c) in content.iter_mut() {
                c["schema"] = if media_type == "multipart/form-data" {
                    json!({
                        "type": "object",
                        "required": ["image"],
                        "additionalProperties": false,
                        "properties": {
                            "image": binary.clone(),
                            "location": { "type": "string", "maxLength": 2048 },
                            "focal_px": { "type": "number", "exclusiveMinimum": 0 },
                            "hint_latitude": { "type": "number", "minimum": -90, "maximum": 90 },
                            "hint_longitude": { "type": "number", "minimum": -180, "maximum": 180 },
                            "hint_radius_m": { "type": "number", "exclusiveMinimum": 0 },
                            "client_ref": { "type": "string", "maxLength": 200 },
                            "callback_url": { "type": "string", "maxLength": 2048 },
                        },
                        // A position hint is the three fields together (else 400 invalid-hint).
                        "dependentRequired": {
                            "hint_latitude": ["hint_longitude", "hint_radius_m"],
                            "hint_longitude": ["hint_latitude", "hint_radius_m"],
                            "hint_radius_m": ["hint_latitude", "hint_longitude"],
                        },
                    })
                } else {
                    binary.clone()
                };
            }
        }
    }
    if let Some(body) = doc
        .pointer_mut("/paths/~1v1~1locations/post/requestBody")
        .and_then(Value::as_object_mut)
    {
        body.insert("required".into(), Value::Bool(true));
        if let Some(content) = body.get_mut("content").and_then(Value::as_object_mut) {
            for (media_type, c) in content.iter_mut() {
                if media_type != "application/json" {
                    c["schema"] = binary.clone();
                }
            }
        }
    }
}

//! The live page (`live_page_html`): the rig `.glb` inlined, the live script reading
//! `EventSource('/events')`, a CSP that allows exactly that connection, and nothing of the
//! offline player.

use std::sync::LazyLock;

use triseme_view::{
    CONTENT_SECURITY_POLICY, LIVE_CONTENT_SECURITY_POLICY, LIVE_DEFAULT_TITLE, THREE_BUNDLE, ViewError,
    base64_encode, live_page_html, page_html,
};

use crate::mouth;

static RIG: LazyLock<Vec<u8>> = LazyLock::new(|| mouth::mouth_glb(1));

#[test]
fn the_live_page_holds_the_rig_and_reads_the_event_stream() {
    let html = live_page_html(&RIG, "live <test>").unwrap();
    assert!(html.contains(&format!(
        "id=\"triseme-glb\" data-type=\"model/gltf-binary\" data-encoding=\"base64\">{}</script>",
        base64_encode(&RIG)
    )));
    assert!(html.contains("new EventSource('/events')"));
    assert!(html.contains("<title>live &lt;test&gt;</title>"));
    assert!(html.contains(&format!(
        "<meta http-equiv=\"Content-Security-Policy\" content=\"{LIVE_CONTENT_SECURITY_POLICY}\">"
    )));
    // The offline CSP's refusals, plus the one connection the page makes (same origin only).
    assert!(LIVE_CONTENT_SECURITY_POLICY.starts_with("default-src 'none';"));
    assert!(LIVE_CONTENT_SECURITY_POLICY.ends_with("; connect-src 'self'"));
    assert!(!LIVE_CONTENT_SECURITY_POLICY.contains("media-src"));
    assert!(!CONTENT_SECURITY_POLICY.contains("connect-src"), "the offline page connects nowhere");
    assert_eq!(html.matches(THREE_BUNDLE).count(), 1);
    let own = html.replacen(THREE_BUNDLE, "", 1);
    for needle in ["http:", "https:", "//cdn", " src=", " href=", "<link", "import(", "@import", "fetch("] {
        assert!(!own.contains(needle), "the live page outside three.js contains {needle:?}");
    }
    // No offline controls or player: a live stream has no seek bar.
    for offline in ["id=\"play\"", "id=\"seek\"", "id=\"loop\"", "AnimationMixer", "triseme-wav"] {
        assert!(!own.contains(offline), "{offline}");
    }
    assert_eq!(html.matches("<script").count(), 3, "the rig block, three.js and live.js");
    assert_eq!(live_page_html(&RIG, "live <test>").unwrap(), html, "deterministic");
    assert!(live_page_html(&RIG, " ").unwrap().contains(&format!("<title>{LIVE_DEFAULT_TITLE}</title>")));
}

#[test]
fn the_live_page_refuses_what_it_cannot_show_and_leaves_the_offline_page_alone() {
    let e = live_page_html(b"not a glb", "t").unwrap_err();
    assert!(matches!(e, ViewError::Glb { .. }), "{e}");
    let offline = page_html(&RIG, None, "t").unwrap();
    assert!(!offline.contains("EventSource"));
    assert!(offline.contains(&format!("content=\"{CONTENT_SECURITY_POLICY}\"")));
}

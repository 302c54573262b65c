//! Writes a viewer page of a synthetic mouth animation on the bundled face topology, for trying
//! the page by hand: `cargo run -p triseme-view --example mouth_page -- OUT.html [--audio]`
//! (`--audio` adds a tone whose loudness follows the jaw, as the page's clock).

#[allow(dead_code)]
#[path = "../tests/it/mouth.rs"]
mod mouth;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().ok_or("usage: mouth_page OUT.html [--audio]")?;
    let audio = args.next().is_some_and(|a| a == "--audio");
    let glb = mouth::mouth_glb(75);
    let wav = audio.then(|| mouth::tone_wav(3.0, 16_000));
    let info = triseme_view::write_page(out.as_ref(), &glb, wav.as_deref(), "mouth test")?;
    println!("{out}: {} bytes, {:?}, audio {:?}", info.bytes, info.glb, info.audio);
    Ok(())
}

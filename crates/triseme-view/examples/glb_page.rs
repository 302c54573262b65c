//! `triseme view` without the CLI: `cargo run -p triseme-view --example glb_page -- ANIM.glb
//! OUT.html [AUDIO.wav]` writes the viewer page of a `.glb` (with the WAV as its clock).

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (glb, out, audio) = match args.as_slice() {
        [glb, out] => (glb, out, None),
        [glb, out, audio] => (glb, out, Some(audio)),
        _ => return Err("usage: glb_page ANIM.glb OUT.html [AUDIO.wav]".into()),
    };
    let title = std::path::Path::new(glb).file_stem().map(|s| s.to_string_lossy().into_owned());
    let info = triseme_view::write_page_from_files(
        out.as_ref(),
        glb.as_ref(),
        audio.map(|a| a.as_ref()),
        title.as_deref().unwrap_or_default(),
    )?;
    println!("{out}: {} bytes; {:?}; audio {:?}", info.bytes, info.glb, info.audio);
    Ok(())
}

//! The few PocketSphinx 0.8 (5prealpha) functions the aligner calls, declared with that
//! version's signatures, behind one safe type.
//!
//! Why not the `pocketsphinx` 0.6.0 wrapper: its segment iterator returns the iterator's own
//! pointer and then advances it in place, so every item already shows the *next* segment (the
//! first is never seen) and the last item points at memory `ps_seg_next` has freed (a
//! segmentation fault on GRID). Its declarations also predate 5prealpha (`ps_start_utt`,
//! `ps_get_hyp` and `ps_seg_iter` lost arguments). `pocketsphinx-sys` is still a dependency:
//! its build script finds and links `libpocketsphinx` and `libsphinxbase` through pkg-config.
//!
//! This is the crate's only `unsafe` code. Every pointer it holds is owned by [`Decoder`] and
//! freed once in `Drop`; strings returned by the library are copied before the next call.
#![allow(unsafe_code)]

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::ptr::NonNull;

// Linked for its build script only (pkg-config → -lpocketsphinx -lsphinxbase).
use pocketsphinx_sys as _;

#[repr(C)]
struct CmdLn {
    _private: [u8; 0],
}
#[repr(C)]
struct PsDecoder {
    _private: [u8; 0],
}
#[repr(C)]
struct PsSeg {
    _private: [u8; 0],
}

unsafe extern "C" {
    fn ps_args() -> *const c_void;
    fn cmd_ln_parse_r(
        inout_cmdln: *mut CmdLn,
        defn: *const c_void,
        argc: i32,
        argv: *mut *mut c_char,
        strict: i32,
    ) -> *mut CmdLn;
    fn cmd_ln_free_r(cmdln: *mut CmdLn) -> c_int;
    fn ps_init(config: *mut CmdLn) -> *mut PsDecoder;
    fn ps_free(ps: *mut PsDecoder) -> c_int;
    fn ps_start_utt(ps: *mut PsDecoder) -> c_int;
    fn ps_process_raw(
        ps: *mut PsDecoder,
        data: *const i16,
        n_samples: usize,
        no_search: c_int,
        full_utt: c_int,
    ) -> c_int;
    fn ps_end_utt(ps: *mut PsDecoder) -> c_int;
    fn ps_get_hyp(ps: *mut PsDecoder, out_best_score: *mut i32) -> *const c_char;
    fn ps_seg_iter(ps: *mut PsDecoder) -> *mut PsSeg;
    fn ps_seg_next(seg: *mut PsSeg) -> *mut PsSeg;
    fn ps_seg_word(seg: *mut PsSeg) -> *const c_char;
    fn ps_seg_frames(seg: *mut PsSeg, out_sf: *mut c_int, out_ef: *mut c_int);
}

/// Why a decoder call failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Failure {
    /// `cmd_ln_parse_r` refused the options.
    Options,
    /// `ps_init` returned NULL.
    Init,
    /// `ps_start_utt`, `ps_process_raw` or `ps_end_utt` failed.
    Utterance(&'static str),
}

/// One segment of the best path: `(word, first frame, last frame)`, frames inclusive.
pub(super) type Segment = (String, i32, i32);

/// A PocketSphinx decoder made from command-line style options.
pub(super) struct Decoder {
    ps: NonNull<PsDecoder>,
    // The option strings, alive as long as the decoder (sphinxbase copies them, but keeping
    // them costs nothing and does not depend on that).
    _args: Vec<CString>,
}

impl Decoder {
    /// `args[0]` is a program name (skipped by sphinxbase, as `argv[0]` is); the rest are
    /// `-name value` pairs. No argument may contain a NUL byte (checked by the caller).
    pub(super) fn new(args: &[String]) -> Result<Decoder, Failure> {
        let c_args: Vec<CString> = args
            .iter()
            .map(|a| CString::new(a.as_bytes()).map_err(|_| Failure::Options))
            .collect::<Result<_, _>>()?;
        let mut argv: Vec<*mut c_char> = c_args.iter().map(|a| a.as_ptr().cast_mut()).collect();
        let argc = i32::try_from(argv.len()).map_err(|_| Failure::Options)?;
        // SAFETY: `ps_args()` is a static table; `argv` holds `argc` valid NUL-terminated
        // strings that outlive the call (sphinxbase only reads them).
        let config = unsafe { cmd_ln_parse_r(std::ptr::null_mut(), ps_args(), argc, argv.as_mut_ptr(), 1) };
        if config.is_null() {
            return Err(Failure::Options);
        }
        // SAFETY: `config` is a valid configuration; `ps_init` takes its own reference.
        let ps = unsafe { ps_init(config) };
        // SAFETY: our reference to `config` is released exactly once, here.
        unsafe { cmd_ln_free_r(config) };
        let ps = NonNull::new(ps).ok_or(Failure::Init)?;
        Ok(Decoder { ps, _args: c_args })
    }

    /// Decodes `pcm` (16-bit samples at the configured rate) as one utterance and returns the
    /// best path's segments, or `Ok(None)` when the search found no hypothesis.
    pub(super) fn decode(&mut self, pcm: &[i16]) -> Result<Option<Vec<Segment>>, Failure> {
        let ps = self.ps.as_ptr();
        // SAFETY: `ps` is a live decoder owned by `self`; `pcm` is valid for `pcm.len()` reads.
        unsafe {
            if ps_start_utt(ps) < 0 {
                return Err(Failure::Utterance("ps_start_utt failed"));
            }
            if ps_process_raw(ps, pcm.as_ptr(), pcm.len(), 0, 1) < 0 {
                return Err(Failure::Utterance("processing the audio failed"));
            }
            if ps_end_utt(ps) < 0 {
                return Err(Failure::Utterance("ps_end_utt failed"));
            }
            let mut score = 0i32;
            if ps_get_hyp(ps, &mut score).is_null() {
                return Ok(None);
            }
            let mut out = Vec::new();
            let mut seg = ps_seg_iter(ps);
            while !seg.is_null() {
                let word = ps_seg_word(seg);
                let word = if word.is_null() {
                    String::new()
                } else {
                    CStr::from_ptr(word).to_string_lossy().into_owned()
                };
                let (mut first, mut last) = (0 as c_int, 0 as c_int);
                ps_seg_frames(seg, &mut first, &mut last);
                out.push((word, first, last));
                // Frees the iterator and returns NULL after the last segment.
                seg = ps_seg_next(seg);
            }
            Ok(Some(out))
        }
    }
}

impl Drop for Decoder {
    fn drop(&mut self) {
        // SAFETY: the decoder is freed exactly once; no segment iterator outlives `decode`.
        unsafe { ps_free(self.ps.as_ptr()) };
    }
}

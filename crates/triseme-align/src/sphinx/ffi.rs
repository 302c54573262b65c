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
use std::sync::{Mutex, MutexGuard};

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
    fn ps_get_n_frames(ps: *mut PsDecoder) -> c_int;
    fn err_set_logfile(path: *const c_char) -> c_int;
    // The C library's: the log file is buffered.
    fn fflush(stream: *mut c_void) -> c_int;
}

/// Serialises every call into the library: sphinxbase's log file is process-wide (`ps_init`
/// with `-logfn` closes the previous one), so no call may log while another opens a decoder.
static LIBRARY: Mutex<()> = Mutex::new(());

/// Takes [`LIBRARY`]; a panic while it was held leaves nothing half-done that a later call
/// depends on, so poisoning is ignored.
fn library() -> MutexGuard<'static, ()> {
    LIBRARY.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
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
        let _library = library();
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
        self.start()?;
        self.process(pcm, true)?;
        self.end()?;
        if self.hypothesis().is_none() {
            return Ok(None);
        }
        Ok(self.best_path())
    }

    /// Starts an utterance (`ps_start_utt`).
    pub(super) fn start(&mut self) -> Result<(), Failure> {
        let _library = library();
        // SAFETY: `ps` is a live decoder owned by `self`.
        if unsafe { ps_start_utt(self.ps.as_ptr()) } < 0 {
            return Err(Failure::Utterance("ps_start_utt failed"));
        }
        Ok(())
    }

    /// Feeds samples to the utterance in progress. `full_utt` says `pcm` is the whole
    /// utterance (batch cepstral mean normalisation); otherwise the samples are a block of a
    /// stream and the normalisation uses a running estimate (sphinxbase switches to `prior`).
    pub(super) fn process(&mut self, pcm: &[i16], full_utt: bool) -> Result<(), Failure> {
        let _library = library();
        // SAFETY: `ps` is a live decoder owned by `self`; `pcm` is valid for `pcm.len()` reads
        // and the library copies what it keeps.
        let r =
            unsafe { ps_process_raw(self.ps.as_ptr(), pcm.as_ptr(), pcm.len(), 0, c_int::from(full_utt)) };
        if r < 0 {
            return Err(Failure::Utterance("processing the audio failed"));
        }
        Ok(())
    }

    /// Ends the utterance in progress (`ps_end_utt`): the search is finalised.
    pub(super) fn end(&mut self) -> Result<(), Failure> {
        let _library = library();
        // SAFETY: `ps` is a live decoder owned by `self`.
        if unsafe { ps_end_utt(self.ps.as_ptr()) } < 0 {
            return Err(Failure::Utterance("ps_end_utt failed"));
        }
        Ok(())
    }

    /// [`Decoder::end`] with the library's log pointed at `log` (appending) and flushed after,
    /// so what the end of the utterance logs (the running cepstral mean's update) is in `log`
    /// whatever decoder was made since (a decoder's `-logfn` is the process-wide log only
    /// until the next decoder is made). `log` must not contain a NUL byte.
    pub(super) fn end_logged(&mut self, log: &std::path::Path) -> Result<(), Failure> {
        let path = CString::new(log.as_os_str().as_encoded_bytes()).map_err(|_| Failure::Options)?;
        let _library = library();
        // SAFETY: `path` is a valid NUL-terminated string for the call (the library opens the
        // file and keeps no pointer to it); `ps` is a live decoder owned by `self`; `fflush(NULL)`
        // flushes every open output stream and takes no pointer of ours.
        unsafe {
            err_set_logfile(path.as_ptr());
            let ended = ps_end_utt(self.ps.as_ptr());
            fflush(std::ptr::null_mut());
            if ended < 0 {
                return Err(Failure::Utterance("ps_end_utt failed"));
            }
        }
        Ok(())
    }

    /// Frames searched so far in this utterance (`ps_get_n_frames`).
    pub(super) fn frames(&mut self) -> i32 {
        let _library = library();
        // SAFETY: `ps` is a live decoder owned by `self`; the call only reads a counter.
        unsafe { ps_get_n_frames(self.ps.as_ptr()) }
    }

    /// The best hypothesis as text (`ps_get_hyp`): the recognised words separated by spaces,
    /// `None` when there is none. During an utterance it is the partial hypothesis.
    pub(super) fn hypothesis(&mut self) -> Option<String> {
        let mut score = 0i32;
        let _library = library();
        // SAFETY: `ps` is a live decoder owned by `self`; the returned string is owned by the
        // decoder and valid until the next decoder call, so it is copied at once.
        unsafe {
            let hyp = ps_get_hyp(self.ps.as_ptr(), &mut score);
            if hyp.is_null() { None } else { Some(CStr::from_ptr(hyp).to_string_lossy().into_owned()) }
        }
    }

    /// The segments of the best path (`ps_seg_iter`): of the finished utterance after
    /// [`Decoder::end`], or during one the back-trace from the best unit that has ended by the
    /// latest searched frame (a partial result that later frames may revise). `None` when the
    /// search has no hypothesis (yet).
    pub(super) fn best_path(&mut self) -> Option<Vec<Segment>> {
        let ps = self.ps.as_ptr();
        let _library = library();
        // SAFETY: `ps` is a live decoder owned by `self`. The iterator is walked to its end, and
        // `ps_seg_next` frees it and returns NULL after the last segment, so none is leaked or
        // used after it is freed; each word string is copied before the iterator moves on.
        unsafe {
            let mut seg = ps_seg_iter(ps);
            if seg.is_null() {
                return None;
            }
            let mut out = Vec::new();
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
                seg = ps_seg_next(seg);
            }
            Some(out)
        }
    }
}

// SAFETY: a PocketSphinx decoder has no thread affinity (no thread-local state); `Decoder` owns
// it exclusively and every call takes `&mut self`, so moving it to another thread cannot race.
// The library's one process-wide state, the log file, is guarded by [`LIBRARY`].
unsafe impl Send for Decoder {}

impl Drop for Decoder {
    fn drop(&mut self) {
        let _library = library();
        // SAFETY: the decoder is freed exactly once; no segment iterator outlives `decode`.
        unsafe { ps_free(self.ps.as_ptr()) };
    }
}

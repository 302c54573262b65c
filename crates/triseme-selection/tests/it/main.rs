//! Integration tests of triseme-selection.

//! Integration tests of `triseme-view`: the page's HTML (`page`), the input checks (`inspect`),
//! and the page in headless Chromium (`headless`, skipped without Chromium).

mod headless;
mod inspect;
mod live_page;
mod mouth;
mod page;

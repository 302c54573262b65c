//! The options that say how to read an alignment file written by another tool (issue 13):
//! which tier, whose speech, which label set, which utterance of a master label file.

use triseme::stages::formats::{LabelChoice, ReadOptions, TierChoice};

/// How `--alignment` is read (flattened into the commands that read one).
#[derive(clap::Args, Debug, Clone, Default)]
pub(crate) struct AlignmentArgs {
    /// The phone tier to read (TextGrid, MFA JSON/CSV), e.g. "phone" or "Speaker1 - phones";
    /// default: the model's phone_tier if present, else the only phone tier of the file.
    #[arg(long, conflicts_with = "speaker")]
    pub tier: Option<String>,
    /// Read this speaker's tier ("SPEAKER - phones" or "SPEAKER - phone": multi-speaker MFA, FAVE).
    #[arg(long)]
    pub speaker: Option<String>,
    /// The label set of the phone labels: auto (detected and reported), arpabet, ipa or sampa.
    #[arg(long, default_value = "auto")]
    pub labels: LabelChoice,
    /// The utterance to read from an HTK master label file (#!MLF!#) holding several.
    #[arg(long)]
    pub utterance: Option<String>,
}

impl AlignmentArgs {
    /// The reader options; `config_tier` is the model's (or build config's) `phone_tier`.
    pub(crate) fn options(&self, config_tier: &str) -> ReadOptions {
        let tier = match (&self.tier, &self.speaker) {
            (Some(t), _) => TierChoice::Exact(t.clone()),
            (None, Some(s)) => TierChoice::Speaker(s.clone()),
            (None, None) => TierChoice::Preferred(config_tier.to_owned()),
        };
        ReadOptions { tier, labels: self.labels, utterance: self.utterance.clone() }
    }
}

/// `--tier` / `--speaker` for commands that read a corpus (its alignments beside the landmarks).
#[derive(clap::Args, Debug, Clone, Default)]
pub(crate) struct TierArgs {
    /// The phone tier of the corpus's alignments (overrides the model's phone_tier).
    #[arg(long, conflicts_with = "speaker")]
    pub tier: Option<String>,
    /// Read this speaker's phone tier ("SPEAKER - phones") of the corpus's alignments.
    #[arg(long)]
    pub speaker: Option<String>,
}

impl TierArgs {
    /// The `phone_tier` to load the corpus with (a tier or speaker name, see `CorpusConfig`).
    pub(crate) fn phone_tier(&self, config_tier: &str) -> String {
        self.tier.clone().or_else(|| self.speaker.clone()).unwrap_or_else(|| config_tier.to_owned())
    }
}

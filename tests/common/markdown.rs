//! The fenced blocks of a Markdown page, for the tests that check the guide.

/// A fenced code block.
#[derive(Debug)]
pub struct Block {
    /// The words after the opening fence.
    pub info: Vec<String>,
    pub body: String,
    /// The line of the opening fence, from 1.
    pub line: usize,
}

impl Block {
    pub fn kind(&self) -> &str {
        self.info.first().map(String::as_str).unwrap_or("")
    }
    pub fn has(&self, word: &str) -> bool {
        self.info.iter().skip(1).any(|w| w == word)
    }
    pub fn file(&self) -> Option<&str> {
        self.info.iter().find_map(|w| w.strip_prefix("file="))
    }
}

/// The fenced blocks of a page, and its text outside them.
pub fn blocks(text: &str) -> (Vec<Block>, String) {
    let mut found = Vec::new();
    let mut prose = String::new();
    let mut open: Option<Block> = None;
    for (i, line) in text.lines().enumerate() {
        match (&mut open, line.strip_prefix("```")) {
            (None, Some(info)) => {
                open = Some(Block {
                    info: info.split_whitespace().map(str::to_string).collect(),
                    body: String::new(),
                    line: i + 1,
                })
            }
            (Some(_), Some(rest)) if rest.trim().is_empty() => found.push(open.take().unwrap()),
            (Some(block), _) => {
                block.body.push_str(line);
                block.body.push('\n');
            }
            (None, None) => {
                prose.push_str(line);
                prose.push('\n');
            }
        }
    }
    assert!(open.is_none(), "a fenced block is not closed: {open:?}");
    (found, prose)
}

//! The example worlds of `worlds/`, built into the program: the web build has no file system,
//! and both apps list them in File > Examples. A test checks that every `worlds/*.toml` is here.

/// One built-in world file.
#[derive(Debug, Clone, Copy)]
pub struct Example {
    /// The file's stem (`s1`, `u_trap`): what the menu lists and `?example=` names.
    pub stem: &'static str,
    /// The world file's TOML text.
    pub toml: &'static str,
}

macro_rules! examples {
    ($($stem:literal),* $(,)?) => {
        /// Every world of `worlds/`, the paper's first, then the others by name.
        pub const EXAMPLES: &[Example] = &[
            $(Example { stem: $stem, toml: include_str!(concat!("../../worlds/", $stem, ".toml")) },)*
        ];
    };
}

examples!(
    "s1",
    "s1_dynamic",
    "s1_initial_error",
    "s1_noise",
    "s2a",
    "s2b",
    "s3",
    "s4",
    "clutter",
    "corridor",
    "gap_shutter",
    "head_on",
    "overtake",
    "patrol_goal",
    "u_trap",
    "u_trap_printed",
    "nested_trap",
);

/// The paper's S1 (Fig. 9), the world both apps open first.
pub const S1: &str = include_str!("../../worlds/s1.toml");

/// The example called `stem`.
pub fn find(stem: &str) -> Option<&'static Example> {
    EXAMPLES.iter().find(|e| e.stem == stem)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_world_file_is_built_in_and_valid() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds");
        let mut stems: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| {
                let p = e.unwrap().path();
                (p.extension()? == "toml")
                    .then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
            })
            .collect();
        stems.sort();
        let mut built_in: Vec<String> = EXAMPLES.iter().map(|e| e.stem.to_owned()).collect();
        built_in.sort();
        assert_eq!(built_in, stems, "worlds/ and EXAMPLES differ");
        for e in EXAMPLES {
            crate::world::parse_world(e.toml, e.stem)
                .unwrap_or_else(|err| panic!("{}: {err}", e.stem));
        }
        assert_eq!(find("s1").map(|e| e.toml), Some(S1));
        assert!(find("nope").is_none());
    }
}

//! Hostile inputs to the front end: each test is named after what broke.

use texl::check::{FileSystemLoader, MemoryLoader, check_source};

fn rendered(name: &str, source: &str, loader: &dyn texl::check::SourceLoader) -> String {
    check_source(name, source, loader)
        .expect_err("the script has errors")
        .render(false)
}

#[test]
fn a_byte_order_mark_at_the_start_is_skipped() {
    let source = "\u{feff}texture t() -> float { 1.0 }\n";
    assert!(check_source("bom.texl", source, &MemoryLoader::new()).is_ok());
    // Spans stay offsets into the text as read: an error after the mark is
    // underlined where it is.
    let source = "\u{feff}texture t() -> float { P }\n";
    let diagnostics = check_source("bom.texl", source, &MemoryLoader::new()).unwrap_err();
    let span = diagnostics.items[0].span;
    assert_eq!(&source[span.range()], "P");
    // Anywhere else it is still a stray character.
    let inside = "texture t() -> float { \u{feff}1.0 }\n";
    assert!(rendered("x.texl", inside, &MemoryLoader::new()).contains("unexpected character"));
}

#[test]
fn import_of_a_file_that_is_not_texl_is_refused_without_echoing_it() {
    let loader = MemoryLoader::new().with("secrets.env", "API_TOKEN=hunter2\n");
    let text = rendered(
        "main.texl",
        "import \"secrets.env\";\ntexture t() -> float { 1.0 }\n",
        &loader,
    );
    assert!(
        text.contains("only `.texl` files can be imported"),
        "{text}"
    );
    assert!(!text.contains("hunter2"), "{text}");
    let text = rendered(
        "main.texl",
        "import \"/etc/passwd\";\ntexture t() -> float { 1.0 }\n",
        &FileSystemLoader,
    );
    assert!(!text.contains("root:"), "{text}");
}

#[test]
fn import_of_a_directory_or_fifo_named_texl_is_refused() {
    let dir = std::env::temp_dir().join(format!("texl-import-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("folder.texl")).unwrap();
    let main = dir.join("main.texl");
    let text = rendered(
        &main.to_string_lossy(),
        "import \"folder.texl\";\ntexture t() -> float { 1.0 }\n",
        &FileSystemLoader,
    );
    assert!(text.contains("it is a directory"), "{text}");
    // A FIFO would block the reader forever; it is refused before opening.
    let fifo = dir.join("pipe.texl");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|status| status.success()) {
        let text = rendered(
            &main.to_string_lossy(),
            "import \"pipe.texl\";\ntexture t() -> float { 1.0 }\n",
            &FileSystemLoader,
        );
        assert!(text.contains("not a regular file"), "{text}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn diagnostic_of_a_twenty_megabyte_line_is_bounded() {
    let source = format!(
        "texture t() -> float {{ {} 1.0 }}\n",
        "1.0 + ".repeat(3_500_000)
    );
    let text = rendered("long.texl", &source, &MemoryLoader::new());
    assert!(text.len() < 2048, "{} bytes of diagnostics", text.len());
    assert!(text.contains("too large"), "{text}");
    // The column is still the real one: the limit is at byte 16 MiB.
    assert!(text.contains("long.texl:1:16777217 ]"), "{text}");
}

#[test]
fn diagnostic_of_a_hundred_thousand_parens_is_bounded() {
    let source = format!("texture t() -> float {{ {} }}\n", "(".repeat(100_000));
    let text = rendered("parens.texl", &source, &MemoryLoader::new());
    assert!(text.len() < 2048, "{} bytes of diagnostics", text.len());
    assert!(text.contains("nested too deeply"), "{text}");
}

#[test]
fn diagnostic_in_the_middle_of_a_long_line_shows_the_span_and_its_real_column() {
    let prefix = format!(
        "texture t() -> float {{ let x = 1.0{};",
        " + 1.0".repeat(400)
    );
    let source = format!("{prefix} x + true }}\n");
    let diagnostics = check_source("middle.texl", &source, &MemoryLoader::new()).unwrap_err();
    let text = diagnostics.render(false);
    assert!(text.len() < 4096, "{} bytes of diagnostics", text.len());
    assert!(
        text.contains(" x + true }"),
        "the span's context is shown: {text}"
    );
    assert!(text.contains('…'), "the cut is marked: {text}");
    let start = diagnostics.items[0].span.start;
    assert!(start > 2000, "the error is far along the line");
    let header = format!("middle.texl:1:{} ]", start + 1);
    assert!(text.contains(&header), "{header} in {text}");
}

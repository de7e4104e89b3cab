//! Transactional output folders (issue 10, `reproduce`): nothing appears in the
//! target until everything is written; obstacles fail before anything moves; stale
//! temporaries of killed runs are cleaned; an unwritable target fails up front.

mod common;

use common::scratch;
use iterdig_io::staging::{remove_stale, temp_name_pid};
use iterdig_io::{IoError, Staging};

fn write(st: &Staging, rel: &str, text: &str) {
    let p = st.dir().join(rel);
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(p, text).unwrap();
}

fn entries(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The text of the file at `p`.
fn text(p: &std::path::Path) -> String {
    std::fs::read_to_string(p).unwrap()
}

#[test]
fn a_new_target_appears_complete_in_one_rename() {
    let root = scratch("st-new");
    let out = root.join("out");
    let st = Staging::begin(&out).unwrap();
    write(&st, "a.json", "1");
    write(&st, "figures/f.png", "png");
    assert!(!out.exists(), "nothing visible before commit");
    let files = st.commit().unwrap();
    assert_eq!(files, [out.join("a.json"), out.join("figures/f.png")]);
    assert_eq!(text(&out.join("figures/f.png")), "png");
    assert_eq!(entries(&root), ["out"], "no staging folder left");
}

#[test]
fn an_existing_target_keeps_other_files_and_gets_every_new_one() {
    let root = scratch("st-old");
    let out = root.join("out");
    std::fs::create_dir_all(out.join("figures")).unwrap();
    std::fs::write(out.join("a.json"), "old").unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let st = Staging::begin(&out).unwrap();
    write(&st, "a.json", "new");
    write(&st, "figures/f.png", "png");
    assert_eq!(text(&out.join("a.json")), "old");
    st.commit().unwrap();
    assert_eq!(text(&out.join("a.json")), "new");
    assert_eq!(text(&out.join("notes.txt")), "mine");
    assert_eq!(entries(&root), ["out"]);
}

#[test]
fn an_obstacle_fails_before_anything_moves() {
    let root = scratch("st-obstacle");
    let out = root.join("out");
    std::fs::create_dir_all(out.join("b.svg")).unwrap(); // a folder where a figure goes
    std::fs::write(out.join("a.json"), "old").unwrap();
    let st = Staging::begin(&out).unwrap();
    write(&st, "a.json", "new");
    write(&st, "b.svg", "svg");
    let err = st.commit().unwrap_err();
    assert!(matches!(err, IoError::Invalid { .. }), "{err}");
    assert!(
        err.to_string()
            .contains("is a folder where an output file goes"),
        "{err}"
    );
    assert_eq!(text(&out.join("a.json")), "old", "untouched");
    assert_eq!(entries(&root), ["out"], "staging removed on failure");
}

#[test]
fn a_target_that_cannot_be_a_folder_fails_at_begin() {
    let root = scratch("st-file");
    let f = root.join("cut_A.csv");
    std::fs::write(&f, "x").unwrap();
    let err = Staging::begin(&f).unwrap_err();
    assert!(
        err.to_string()
            .contains("exists and is a regular file, not a folder"),
        "{err}"
    );
    let err = Staging::begin(&f.join("sub")).unwrap_err();
    assert!(
        matches!(err, IoError::Io { .. } | IoError::Invalid { .. }),
        "{err}"
    );
    assert_eq!(entries(&root), ["cut_A.csv"]);
}

#[test]
fn dropping_without_commit_leaves_nothing() {
    let root = scratch("st-drop");
    let st = Staging::begin(&root.join("out")).unwrap();
    write(&st, "a.json", "1");
    drop(st);
    assert!(entries(&root).is_empty());
}

#[cfg(unix)]
fn inode(p: &std::path::Path) -> u64 {
    use std::os::unix::fs::MetadataExt;
    std::fs::symlink_metadata(p).unwrap().ino()
}

/// An existing target is replaced by one rename (its inode changes), never file by
/// file; the user's own files, nested ones and links included, are in the new folder
/// as the very same files (hard links), and the old folder is gone.
#[cfg(unix)]
#[test]
fn an_existing_target_is_swapped_whole_with_the_users_files_carried_over() {
    let root = scratch("st-swap");
    let out = root.join("out");
    std::fs::create_dir_all(out.join("figures")).unwrap();
    std::fs::create_dir_all(out.join("mine/deep")).unwrap();
    std::fs::write(out.join("a.json"), "old").unwrap();
    std::fs::write(out.join("figures/keep.txt"), "k").unwrap();
    std::fs::write(out.join("mine/deep/data.csv"), "1,2").unwrap();
    std::os::unix::fs::symlink("a.json", out.join("link")).unwrap();
    let (dir_before, data_before) = (inode(&out), inode(&out.join("mine/deep/data.csv")));
    let st = Staging::begin(&out).unwrap();
    write(&st, "a.json", "new");
    write(&st, "figures/f.png", "png");
    assert_eq!(
        st.planned().unwrap(),
        [out.join("a.json"), out.join("figures/f.png")]
    );
    st.commit().unwrap();
    assert_ne!(
        inode(&out),
        dir_before,
        "the folder was swapped, not edited"
    );
    assert_eq!(text(&out.join("a.json")), "new");
    assert_eq!(text(&out.join("figures/f.png")), "png");
    assert_eq!(text(&out.join("figures/keep.txt")), "k");
    assert_eq!(inode(&out.join("mine/deep/data.csv")), data_before);
    assert_eq!(
        std::fs::read_link(out.join("link")).unwrap(),
        std::path::Path::new("a.json")
    );
    assert_eq!(entries(&root), ["out"]);
}

/// A crash between the two renames of a swap leaves no target and the complete old
/// folder beside it: the next run puts it back before anything else.
#[test]
fn an_interrupted_swap_is_undone_by_the_next_run() {
    let root = scratch("st-undo");
    let dead = 4_194_304u32;
    let old = root.join(format!(".out.old-{dead}-3"));
    std::fs::create_dir_all(&old).unwrap();
    std::fs::write(old.join("a.json"), "previous").unwrap();
    std::fs::create_dir(root.join(format!(".out.staging-{dead}-2"))).unwrap();
    let out = root.join("out");
    let st = Staging::begin(&out).unwrap();
    assert_eq!(text(&out.join("a.json")), "previous");
    drop(st);
    assert_eq!(entries(&root), ["out"]);
}

#[test]
fn stale_temporaries_of_dead_processes_are_removed_and_live_ones_kept() {
    assert_eq!(temp_name_pid(".out.old-5-0"), Some(5));
    assert_eq!(temp_name_pid(".table1.json.tmp-123-4"), Some(123));
    assert_eq!(temp_name_pid(".fig.png.tmp-77-0.png"), Some(77));
    assert_eq!(temp_name_pid(".out.staging-9-12"), Some(9));
    for not_ours in [
        "table1.json",
        ".hidden",
        ".x.tmp-a-1",
        ".x.tmp-1-",
        ".x.tmp-1-2.p-ng",
        ".x.staging-1-2.png",
    ] {
        assert_eq!(temp_name_pid(not_ours), None, "{not_ours}");
    }
    let root = scratch("st-stale");
    let out = root.join("out");
    std::fs::create_dir_all(out.join("figures")).unwrap();
    // pid 4194304 is above Linux's largest pid: never alive.
    let dead = 4_194_304u32;
    let me = std::process::id();
    for n in [
        format!(".table1.json.tmp-{dead}-3"),
        format!("figures/.a.png.tmp-{dead}-0.png"),
        format!(".table1.json.tmp-{me}-99"),
        ".user-file".to_string(),
    ] {
        std::fs::write(out.join(n), "x").unwrap();
    }
    std::fs::create_dir(root.join(format!(".out.staging-{dead}-1"))).unwrap();
    let st = Staging::begin(&out).unwrap();
    drop(st);
    let mut left = entries(&out);
    left.retain(|n| n != "figures");
    assert_eq!(
        left,
        [
            format!(".table1.json.tmp-{me}-99"),
            ".user-file".to_string()
        ]
    );
    assert!(entries(&out.join("figures")).is_empty());
    assert_eq!(entries(&root), ["out"]);
    assert!(
        remove_stale(&out).is_empty(),
        "our own temporaries are never stale"
    );
}

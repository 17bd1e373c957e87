//! `fmuResourceLocation` (an RFC 3986 URI of the unzipped `resources` folder) to a path, and
//! where the robot files are inside it.
//!
//! Accepted: `file:///abs/path`, `file:/abs/path`, `file://localhost/abs/path` (the scheme and
//! host are case-insensitive), percent-decoded (`%20`, UTF-8 sequences such as `%C3%A9`), with or
//! without a trailing slash. A `?query` or `#fragment` ends the path (a literal `?` or `#` in a
//! folder name must be percent-encoded, as `Path::as_uri` and `Url::from_file_path` do). A plain
//! absolute path is accepted as it is (some importers pass one). Everything else (another host,
//! another scheme, a relative reference, a bad escape) is an error that names the problem.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// Folder of `resources/` that holds `<robot>.toml` and `<robot>.urdf`.
pub const ROBOTS_SUBDIR: &str = "robots";

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UriError(pub String);

impl std::fmt::Display for UriError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The local path named by a `file` URI (see the module documentation for the accepted forms).
pub fn file_uri_to_path(uri: &str) -> Result<PathBuf, UriError> {
    let err = |why: &str| Err(UriError(format!("resource location \"{uri}\": {why}")));
    if uri.starts_with('/') {
        return Ok(PathBuf::from(uri));
    }
    let Some(colon) = uri.find(':') else {
        return err("not a URI (no scheme) and not an absolute path");
    };
    let (scheme, rest) = (&uri[..colon], &uri[colon + 1..]);
    if !scheme.eq_ignore_ascii_case("file") {
        return err("only file: URIs are supported");
    }
    // Everything from the first '?' or '#' on is a query or fragment, not part of the path.
    let rest = &rest[..rest.find(['?', '#']).unwrap_or(rest.len())];
    let path = if let Some(after) = rest.strip_prefix("//") {
        let (host, path) = after.split_at(after.find('/').unwrap_or(after.len()));
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return err(&format!("host \"{host}\" is not this machine (expected file:///path or file://localhost/path)"));
        }
        path
    } else {
        rest
    };
    if !path.starts_with('/') {
        return err("the path is not absolute");
    }
    let bytes = percent_decode(path)
        .map_err(|why| UriError(format!("resource location \"{uri}\": {why}")))?;
    if bytes.contains(&0) {
        return err("the path contains an encoded NUL byte");
    }
    path_from_bytes(bytes).ok_or_else(|| {
        UriError(format!(
            "resource location \"{uri}\": the path is not UTF-8, which this platform needs"
        ))
    })
}

/// The path of a file URI's decoded bytes: any bytes on Unix; elsewhere UTF-8, with the leading
/// slash of a drive path (`/C:/...`) dropped.
#[cfg(unix)]
fn path_from_bytes(bytes: Vec<u8>) -> Option<PathBuf> {
    use std::os::unix::ffi::OsStringExt;
    Some(PathBuf::from(OsString::from_vec(bytes)))
}

#[cfg(not(unix))]
fn path_from_bytes(bytes: Vec<u8>) -> Option<PathBuf> {
    let text = String::from_utf8(bytes).ok()?;
    let drive = text.len() >= 3 && text.as_bytes()[2] == b':';
    Some(PathBuf::from(if drive { &text[1..] } else { &text[..] }))
}

fn percent_decode(s: &str) -> Result<Vec<u8>, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = |b: u8| (b as char).to_digit(16);
            match (
                bytes.get(i + 1).copied().and_then(hex),
                bytes.get(i + 2).copied().and_then(hex),
            ) {
                (Some(hi), Some(lo)) => out.push((hi * 16 + lo) as u8),
                _ => {
                    return Err(format!(
                        "bad percent-escape at byte {i} (expected %XX with two hex digits)"
                    ))
                }
            }
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Ok(out)
}

/// The `resources` folder next to the FMU's own binary (`<unzipped>/binaries/linux64/X.so` ->
/// `<unzipped>/resources`), for importers that pass no resource location. None if the shared
/// library's path cannot be found or has no such folder.
pub fn resources_next_to_binary() -> Option<PathBuf> {
    let library = own_library_path()?;
    let dir = library.parent()?.parent()?.parent()?.join("resources");
    dir.is_dir().then_some(dir)
}

#[cfg(target_os = "linux")]
fn own_library_path() -> Option<PathBuf> {
    use std::ffi::{c_char, c_int, c_void, CStr};
    #[repr(C)]
    struct DlInfo {
        dli_fname: *const c_char,
        dli_fbase: *mut c_void,
        dli_sname: *const c_char,
        dli_saddr: *mut c_void,
    }
    unsafe extern "C" {
        // glibc (libc.so.6 since 2.34; libdl before) and musl.
        fn dladdr(addr: *const c_void, info: *mut DlInfo) -> c_int;
    }
    let mut info = DlInfo {
        dli_fname: std::ptr::null(),
        dli_fbase: std::ptr::null_mut(),
        dli_sname: std::ptr::null(),
        dli_saddr: std::ptr::null_mut(),
    };
    // SAFETY: dladdr only reads the address (of a function of this library) and fills `info`;
    // dli_fname, when non-NULL, is a NUL-terminated path owned by the dynamic loader.
    let found = unsafe { dladdr(own_library_path as *const c_void, &mut info) };
    if found == 0 || info.dli_fname.is_null() {
        return None;
    }
    let name = unsafe { CStr::from_ptr(info.dli_fname) };
    use std::os::unix::ffi::OsStringExt;
    let path = PathBuf::from(OsString::from_vec(name.to_bytes().to_vec()));
    path.is_absolute().then_some(path)
}

#[cfg(not(target_os = "linux"))]
fn own_library_path() -> Option<PathBuf> {
    None
}

/// `<resources>/robots`.
pub fn robots_dir(resources: &Path) -> PathBuf {
    resources.join(ROBOTS_SUBDIR)
}

/// The default motion database packed by `make fmu` (built from the repository's data/).
pub fn default_motion_database(resources: &Path) -> PathBuf {
    resources.join("motion").join("default.agdb")
}

/// The robot names shipped in a robots folder (`*.toml`), sorted.
pub fn available_robots(robots_dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(robots_dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let p = e.path();
            (p.extension()? == "toml").then(|| p.file_stem()?.to_str().map(str::to_owned))?
        })
        .collect();
    names.sort();
    names
}

/// A robot name is a file stem inside the robots folder: letters, digits, '_' and '-' only, so a
/// parameter value can never reach outside it ("../x").
pub fn is_valid_robot_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-')
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(uri: &str) -> PathBuf {
        file_uri_to_path(uri).unwrap_or_else(|e| panic!("{uri}: {e}"))
    }

    #[test]
    fn the_three_file_uri_forms() {
        assert_eq!(
            ok("file:///data/fmu/resources"),
            Path::new("/data/fmu/resources")
        );
        assert_eq!(
            ok("file:/data/fmu/resources"),
            Path::new("/data/fmu/resources")
        );
        assert_eq!(
            ok("file://localhost/data/fmu/resources"),
            Path::new("/data/fmu/resources")
        );
        assert_eq!(ok("FILE://LocalHost/data/x"), Path::new("/data/x"));
        assert_eq!(
            ok("file:///data/fmu/resources/"),
            Path::new("/data/fmu/resources/")
        );
    }

    #[test]
    fn percent_decoding() {
        assert_eq!(
            ok("file:///data/my%20fmu/resources"),
            Path::new("/data/my fmu/resources")
        );
        assert_eq!(ok("file:///data/caf%C3%A9/r"), Path::new("/data/café/r"));
        assert_eq!(ok("file:///data/a%23b%3Fc/r"), Path::new("/data/a#b?c/r"));
        assert_eq!(ok("file:///data/%7Bx%7D"), Path::new("/data/{x}"));
        assert_eq!(ok("file:///data/100%25"), Path::new("/data/100%"));
    }

    #[test]
    fn query_and_fragment_end_the_path() {
        assert_eq!(ok("file:///data/r?x=1"), Path::new("/data/r"));
        assert_eq!(ok("file:///data/r#frag"), Path::new("/data/r"));
    }

    #[test]
    fn plain_absolute_path_is_accepted() {
        assert_eq!(ok("/data/fmu/resources"), Path::new("/data/fmu/resources"));
    }

    #[test]
    fn errors_name_the_problem() {
        let e = |uri: &str| file_uri_to_path(uri).unwrap_err().0;
        assert!(e("http://example.org/r").contains("only file: URIs"));
        assert!(e("file://otherhost/data/r").contains("host \"otherhost\""));
        assert!(e("file:relative/path").contains("not absolute"));
        assert!(e("resources").contains("no scheme"));
        assert!(e("file:///data/bad%2").contains("bad percent-escape"));
        assert!(e("file:///data/bad%zz").contains("bad percent-escape"));
        assert!(e("file:///data/nul%00").contains("NUL"));
    }

    #[test]
    fn robot_names_cannot_escape_the_folder() {
        assert!(is_valid_robot_name("a1"));
        assert!(is_valid_robot_name("aliengo"));
        assert!(!is_valid_robot_name(""));
        assert!(!is_valid_robot_name("../a1"));
        assert!(!is_valid_robot_name("a1.toml"));
        assert!(!is_valid_robot_name("a 1"));
    }

    #[test]
    fn available_robots_lists_the_repo_robots() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
        assert_eq!(available_robots(&dir), ["a1", "aliengo", "laikago"]);
        assert!(available_robots(Path::new("/nonexistent")).is_empty());
    }
}

//! A tiny XML well-formedness checker and element/attribute helpers for the
//! generated SVG (not every test file uses every helper).
#![allow(dead_code)]

/// Panics unless `svg` is a single well-formed `<svg>` element with the SVG
/// namespace and `width`, `height` and `viewBox`, free of NaN/infinity text.
pub(crate) fn check_svg(svg: &str) {
    assert!(svg.starts_with("<svg "), "does not start with <svg: {:?}", &svg[..svg.len().min(40)]);
    let root = &svg[..svg.find('>').expect("root tag")];
    for a in ["xmlns=\"http://www.w3.org/2000/svg\"", " width=\"", " height=\"", " viewBox=\"0 0 "] {
        assert!(root.contains(a), "root lacks {a}: {root}");
    }
    if let Err(e) = check_xml(svg) {
        panic!("not well-formed XML: {e}");
    }
    for bad in ["NaN", "inf", "-0 ", "-0\""] {
        assert!(!svg.contains(bad), "SVG contains {bad:?}");
    }
}

/// Checks balanced tags, a single root, quoted unique attributes and that
/// `<` and `&` appear only as markup or valid entities.
pub(crate) fn check_xml(s: &str) -> Result<(), String> {
    let mut stack: Vec<&str> = Vec::new();
    let mut roots = 0;
    let mut rest = s;
    while !rest.is_empty() {
        if let Some(after) = rest.strip_prefix('<') {
            let end = after.find('>').ok_or("unterminated tag")?;
            let tag = &after[..end];
            rest = &after[end + 1..];
            if let Some(name) = tag.strip_prefix('/') {
                let open = stack.pop().ok_or_else(|| format!("</{name}> without an open tag"))?;
                if open != name {
                    return Err(format!("<{open}> closed by </{name}>"));
                }
                continue;
            }
            let self_closing = tag.ends_with('/');
            let body = tag.strip_suffix('/').unwrap_or(tag);
            let (name, attrs) = body.split_once(char::is_whitespace).unwrap_or((body, ""));
            check_name(name)?;
            check_attrs(attrs)?;
            if stack.is_empty() {
                roots += 1;
            }
            if !self_closing {
                stack.push(name);
            }
        } else {
            let end = rest.find('<').unwrap_or(rest.len());
            let text = &rest[..end];
            if stack.is_empty() && !text.trim().is_empty() {
                return Err(format!("text outside the root: {text:?}"));
            }
            check_entities(text)?;
            rest = &rest[end..];
        }
    }
    match (stack.last(), roots) {
        (Some(open), _) => Err(format!("<{open}> never closed")),
        (None, 1) => Ok(()),
        (None, n) => Err(format!("{n} root elements")),
    }
}

fn check_name(name: &str) -> Result<(), String> {
    let ok = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || "-_:.".contains(c));
    if ok { Ok(()) } else { Err(format!("bad name {name:?}")) }
}

fn check_attrs(mut attrs: &str) -> Result<(), String> {
    let mut seen = Vec::new();
    loop {
        attrs = attrs.trim_start();
        if attrs.is_empty() {
            return Ok(());
        }
        let (name, after) =
            attrs.split_once('=').ok_or_else(|| format!("attribute without value: {attrs:?}"))?;
        check_name(name)?;
        if seen.contains(&name) {
            return Err(format!("duplicate attribute {name}"));
        }
        seen.push(name);
        let after = after.strip_prefix('"').ok_or_else(|| format!("unquoted attribute {name}"))?;
        let (value, tail) = after.split_once('"').ok_or_else(|| format!("unterminated attribute {name}"))?;
        if value.contains('<') {
            return Err(format!("raw < in attribute {name}"));
        }
        check_entities(value)?;
        if !(tail.is_empty() || tail.starts_with(char::is_whitespace)) {
            return Err(format!("no space after attribute {name}"));
        }
        attrs = tail;
    }
}

fn check_entities(s: &str) -> Result<(), String> {
    if s.contains('\u{0}') {
        return Err("NUL character".into());
    }
    for (i, _) in s.match_indices('&') {
        let entity = &s[i..s[i..].find(';').map_or(s.len(), |j| i + j + 1)];
        let numeric = entity
            .strip_prefix("&#")
            .and_then(|e| e.strip_suffix(';'))
            .is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()));
        if !(numeric || ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"].contains(&entity)) {
            return Err(format!("bad entity {entity:?}"));
        }
    }
    Ok(())
}

/// The opening tags (without `<` and `>`) of every `<name …>` element, in order.
pub(crate) fn elements<'a>(svg: &'a str, name: &str) -> Vec<&'a str> {
    let open = format!("<{name} ");
    svg.match_indices(&open)
        .map(|(i, _)| {
            let tag = &svg[i + 1..];
            &tag[..tag.find('>').expect("tag end")]
        })
        .collect()
}

/// The value of attribute `name` in an opening tag.
pub(crate) fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    Some(&tag[start..start + tag[start..].find('"')?])
}

/// Attribute `name` of `tag` as a number.
pub(crate) fn num(tag: &str, name: &str) -> f64 {
    attr(tag, name).unwrap_or_else(|| panic!("no {name} in {tag}")).parse().expect("number")
}

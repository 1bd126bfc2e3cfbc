//! The text of a `modelDescription.xml` before any parser reads it: attributes of the root
//! element, whether an element occurs, and the FMI 2.0 rewrite that the `fmi` crate's strict
//! parser needs (attributes and `<Annotations>` valid in FMI 2.0 that it rejects, removed). A
//! leaf module.

/// Attributes of FMI 2.0.x descriptions that the `fmi` crate's strict parser rejects although
/// they are valid (schema namespaces on the root, FMI 2.0.4's ScalarVariable attribute).
const TOLERATED_ATTRIBUTES: &[&str] = &[
    "xmlns:xsi",
    "xsi:noNamespaceSchemaLocation",
    "canHandleMultipleSetPerTimeInstant",
];

/// The value of `attr` on the root element (`<fmiModelDescription ...>`).
pub(crate) fn root_attribute(xml: &str, attr: &str) -> Option<String> {
    let start = xml.find("<fmiModelDescription")?;
    let end = start + xml[start..].find('>')?;
    attribute_in(&xml[start..end], attr)
}

fn attribute_in(tag: &str, attr: &str) -> Option<String> {
    let mut from = 0;
    while let Some(pos) = tag[from..].find(attr) {
        let at = from + pos;
        let before_ok = at > 0 && tag[..at].ends_with(|c: char| c.is_whitespace());
        let rest = tag[at + attr.len()..].trim_start();
        if before_ok {
            if let Some(rest) = rest.strip_prefix('=') {
                let rest = rest.trim_start();
                let quote = rest.chars().next()?;
                if quote == '"' || quote == '\'' {
                    let value = &rest[1..];
                    return value.find(quote).map(|e| value[..e].to_string());
                }
            }
        }
        from = at + attr.len();
    }
    None
}

/// Whether an element `<name` (followed by whitespace, `>` or `/`) occurs.
pub(crate) fn has_element(xml: &str, name: &str) -> bool {
    let pat = format!("<{name}");
    xml.match_indices(&pat).any(|(i, _)| {
        xml[i + pat.len()..]
            .chars()
            .next()
            .is_some_and(|c| c.is_whitespace() || c == '>' || c == '/')
    })
}

/// Removes what the `fmi` crate's strict parser rejects but FMI 2.0 allows: the tolerated
/// attributes and `<Annotations>` blocks inside ScalarVariables.
pub(crate) fn tolerate(xml: &str) -> String {
    let mut out = xml.to_string();
    for attr in TOLERATED_ATTRIBUTES {
        out = remove_attribute(&out, attr);
    }
    remove_element(&out, "Annotations")
}

fn remove_attribute(xml: &str, attr: &str) -> String {
    let mut out = String::with_capacity(xml.len());
    let mut rest = xml;
    while let Some(pos) = rest.find(attr) {
        let (head, tail) = rest.split_at(pos);
        let after = &tail[attr.len()..];
        let preceded = head.ends_with(|c: char| c.is_whitespace());
        let value = after.trim_start().strip_prefix('=').map(str::trim_start);
        match (preceded, value) {
            (true, Some(v)) if v.starts_with('"') || v.starts_with('\'') => {
                let quote = v.as_bytes()[0] as char;
                match v[1..].find(quote) {
                    Some(end) => {
                        out.push_str(head);
                        rest = &v[1 + end + 1..];
                    }
                    None => {
                        out.push_str(rest);
                        rest = "";
                    }
                }
            }
            _ => {
                out.push_str(head);
                out.push_str(attr);
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

fn remove_element(xml: &str, name: &str) -> String {
    let open = format!("<{name}");
    let close = format!("</{name}>");
    let mut out = String::with_capacity(xml.len());
    let mut rest = xml;
    let starts = |rest: &str| {
        rest.match_indices(&open).map(|(i, _)| i).find(|&i| {
            rest[i + open.len()..]
                .chars()
                .next()
                .is_some_and(|c| c.is_whitespace() || c == '>' || c == '/')
        })
    };
    while let Some(pos) = starts(rest) {
        out.push_str(&rest[..pos]);
        let tail = &rest[pos..];
        let Some(gt) = tail.find('>') else {
            out.push_str(tail);
            return out;
        };
        if tail[..gt].ends_with('/') {
            rest = &tail[gt + 1..];
        } else if let Some(end) = tail.find(&close) {
            rest = &tail[end + close.len()..];
        } else {
            out.push_str(tail);
            return out;
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerated_attributes_and_annotations_are_removed() {
        let xml = r#"<fmiModelDescription xmlns:xsi="http://x" fmiVersion="2.0" xsi:noNamespaceSchemaLocation='a.xsd'>
<ScalarVariable name="u" canHandleMultipleSetPerTimeInstant="true" causality="input"><Real/><Annotations><Tool name="x"/></Annotations></ScalarVariable>
<VendorAnnotations><Tool name="y"/></VendorAnnotations><Annotations/></fmiModelDescription>"#;
        let out = tolerate(xml);
        assert!(!out.contains("xmlns:xsi"), "{out}");
        assert!(!out.contains("xsi:noNamespace"), "{out}");
        assert!(!out.contains("canHandleMultiple"), "{out}");
        assert!(!out.contains("<Annotations"), "{out}");
        assert!(out.contains("<VendorAnnotations><Tool name=\"y\"/></VendorAnnotations>"));
        assert!(out.contains(r#"fmiVersion="2.0""#));
        assert!(
            out.contains(r#"name="u" "#) && out.contains(r#" causality="input""#),
            "{out}"
        );
        assert_eq!(root_attribute(xml, "fmiVersion").as_deref(), Some("2.0"));
        assert!(has_element(xml, "ScalarVariable"));
        assert!(!has_element(xml, "Scalar"));
    }
}

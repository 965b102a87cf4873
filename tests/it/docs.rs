//! The examples of `docs/` read back through the library and the binary, so that the format
//! documents cannot drift from the code. Each example is a fenced block tagged after its
//! language (```` ```json replay-example ````); each test takes its block and checks what
//! the text around it says. Also: every relative link in the docs and the README leads to a
//! file and heading that exist, and `docs/cli.md` names every flag `--help` lists.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use oprc::formats::env_file;
use oprc::formats::replay::Replay;
use oprc::formats::result_line::{ResultLine, parse_lines};
use oprc::generate::Generator;
use oprc::policy::{Annotation, PolicyContext, PolicySpec, build};
use oprc::world::{DetailReq, NextActions, Patch, PatchInfo, Scenario, ScenarioConfig};

use crate::common::run_oprc_within;

const DEADLINE: Duration = Duration::from_secs(60);

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read_doc(name: &str) -> String {
    let path = root().join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The text of the fenced block in `doc` whose info string is `LANG tag`, without the fences.
fn block(doc: &str, tag: &str) -> String {
    let mut lines = doc.lines();
    let opened = lines.by_ref().any(|l| {
        l.strip_prefix("```")
            .is_some_and(|info| info.split_whitespace().nth(1) == Some(tag))
    });
    assert!(opened, "no block tagged {tag}");
    let mut text = String::new();
    for line in lines.take_while(|l| !l.starts_with("```")) {
        text.push_str(line);
        text.push('\n');
    }
    text
}

fn oprc(dir: &Path, args: &[&str]) -> crate::common::Output {
    let out = run_oprc_within(Some(dir), args, DEADLINE).expect("oprc runs");
    assert_eq!(out.code, Some(0), "oprc {args:?}: {}", out.stderr);
    out
}

#[test]
fn rules_worked_example_covers_the_3x3_map_in_34_steps_as_told() {
    let doc = read_doc("docs/rules.md");
    let text = block(&doc, "rules-example");
    assert_eq!(
        text.trim_end(),
        read_doc("environments/thesis-fig3-1-3x3.env").trim_end(),
        "the example is the thesis map it names"
    );
    let env = Arc::new(env_file::parse(&text).unwrap());
    let mut spec = PolicySpec::named("script");
    spec.params
        .insert("script".into(), block(&doc, "rules-script").trim().into());
    let policy = build(&spec, &PolicyContext { drones: 1, seed: 0 }).unwrap();
    let mut scenario = Scenario::new(env, policy, &ScenarioConfig::default()).unwrap();
    let info = |s: &Scenario<_>, p| s.world().info().get(p).unwrap();
    let far = PatchInfo::FullyObserved(Patch(DetailReq::Far));

    assert_eq!(
        info(&scenario, (0, 0)),
        far,
        "t = 0: the start cell is covered"
    );
    assert_eq!(info(&scenario, (1, 0)), PatchInfo::Unseen);
    scenario.advance_to(10);
    assert_eq!(info(&scenario, (1, 0)), far);
    assert_eq!(
        info(&scenario, (1, 1)),
        PatchInfo::Classified(DetailReq::Close)
    );
    assert_eq!(info(&scenario, (2, 2)), PatchInfo::Unseen);
    scenario.advance_to(24);
    assert_eq!(info(&scenario, (2, 2)), far, "t = 24: every Far cell seen");
    assert!(!scenario.world().is_complete());
    scenario.run_to_end();
    assert!(scenario.world().is_complete());
    assert_eq!(scenario.time(), 34);
}

#[test]
fn env_format_example_has_the_cells_the_text_names() {
    let doc = read_doc("docs/env-format.md");
    let text = block(&doc, "env-example");
    let env = env_file::parse(&text).unwrap();
    assert_eq!(env.footprint().len(), 10);
    let close: Vec<_> = env
        .patches()
        .filter(|(_, p)| p.detail() == DetailReq::Close)
        .map(|(pos, _)| pos)
        .collect();
    assert_eq!(close, [(1, 0), (4, 1)]);
    assert_eq!((env.patch((0, 0)), env.patch((2, 1))), (None, None));
    assert_eq!(env.footprint().default_start(), (0, 1));
    assert!(env.validate((0, 1)).is_ok(), "the map is valid");
    assert_eq!(env_file::write(&env), text, "written back as shown");

    let error = env_file::parse("LL\nLxL").unwrap_err().to_string();
    assert_eq!(error, block(&doc, "env-error").trim_end());
}

/// A replay example must read, verify against the rules, and be exactly what oprc writes.
fn check_replay_example(tag: &str) -> Replay {
    let text = block(&read_doc("docs/replay.md"), tag);
    let replay = Replay::from_json(&text).unwrap_or_else(|e| panic!("{tag}: {e}"));
    assert_eq!(replay.verify().unwrap(), Vec::<String>::new(), "{tag}");
    assert_eq!(
        replay.to_json(),
        text,
        "{tag} is written back byte for byte"
    );
    replay
}

#[test]
fn replay_example_verifies_and_is_what_its_command_writes() {
    let replay = check_replay_example("replay-example");
    assert_eq!((replay.result.completed, replay.result.time), (true, 34));
    let failures: Vec<_> = replay.failures.iter().map(|f| (f.t, f.drone.0)).collect();
    assert_eq!(failures, [(12, 2)], "drone 2 fails at t = 12");
    // The script policy is fixed by the rules, so the command shown records this very file.
    let again = oprc::policy::rerun(&replay, oprc::policy::Programs::Refuse).unwrap();
    assert_eq!(again.replay.to_json(), replay.to_json());
}

#[test]
fn annotated_replay_example_decodes_kept_items_and_shortened_paths() {
    let replay = check_replay_example("replay-annotated-example");
    let [first, second, ..] = &replay.annotations[..] else {
        panic!("at least two annotation entries");
    };
    assert_eq!((first.t, second.t), (0, 10));
    assert!(matches!(first.items[0], Annotation::Edges { .. }));
    assert_eq!(second.items[0], first.items[0], "`0`: the tree unchanged");
    for i in [1, 2] {
        let (Annotation::Path { cells: before, .. }, Annotation::Path { cells: after, .. }) =
            (&first.items[i], &second.items[i])
        else {
            panic!("items 1 and 2 are paths");
        };
        assert_eq!(
            after[..],
            before[1..],
            "`[{i}, 1]`: path {i} less its first cell"
        );
    }
}

#[test]
fn result_line_example_parses_and_is_written_back_as_shown() {
    let text = block(&read_doc("docs/result-line.md"), "result-lines-example");
    let lines = parse_lines(&text).unwrap();
    assert_eq!(lines.len(), 7);
    for (line, shown) in lines.iter().zip(text.lines()) {
        assert_eq!(serde_json::to_string(line).unwrap(), shown);
    }
    let failed: Vec<&ResultLine> = lines.iter().filter(|l| l.error.is_some()).collect();
    assert_eq!(failed.len(), 3);
    assert!(failed.iter().all(|l| !l.completed));
    assert_eq!(lines[1].lower_bound, None, "an invalid map has no bound");
    assert!(lines[0].params.contains_key("close_percent") && lines[2].params.is_empty());
    let persistent = &lines[4..];
    let mut ratios = Vec::new();
    for line in persistent {
        let ratio = line.time as f64 / line.lower_bound.unwrap() as f64;
        ratios.push(ratio);
        let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
        assert_eq!(line.ratio, Some((ratio * 1e6).round() / 1e6));
        assert_eq!(line.moving_average, Some((mean * 1e6).round() / 1e6));
    }
}

#[test]
fn generator_spec_example_writes_the_manifest_and_map_shown() {
    let doc = read_doc("docs/generator-spec.md");
    let spec = block(&doc, "generator-example");
    Generator::from_json(&spec).expect("the example spec parses");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("spec.json"), &spec).unwrap();
    oprc(
        dir.path(),
        &[
            "generate",
            "--spec",
            "spec.json",
            "--count",
            "2",
            "--seed",
            "21",
            "--out",
            "maps",
        ],
    );
    let written = |name: &str| std::fs::read_to_string(dir.path().join("maps").join(name));
    assert_eq!(
        written("manifest.json").unwrap(),
        block(&doc, "manifest-example")
    );
    let map = block(&doc, "generated-map-example");
    assert_eq!(written("map-0000.env").unwrap(), map);
    let env = env_file::parse(&map).unwrap();
    assert_eq!(env.patch((6, 3)), None, "the hole");
    assert_eq!(
        env.footprint().neighbors((6, 3)).count(),
        8,
        "a hole of one cell, inside the map"
    );
}

#[test]
fn protocol_session_is_the_exchange_oprc_has() {
    let doc = read_doc("docs/external-policy.md");
    let messages = block(&doc, "protocol-messages");
    let replies = block(&doc, "protocol-replies");
    for reply in replies.lines() {
        let value: serde_json::Value = serde_json::from_str(reply).unwrap();
        let _: NextActions = serde_json::from_value(value["commands"].clone()).unwrap();
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("replies.txt"), &replies).unwrap();
    // Logs each line it is sent and answers with the next reply of the doc.
    std::fs::write(
        dir.path().join("answer.py"),
        "import sys\n\
         replies = open('replies.txt').read().splitlines()\n\
         log = open('messages.txt', 'w')\n\
         for i, line in enumerate(sys.stdin):\n\
         \x20   log.write(line)\n\
         \x20   log.flush()\n\
         \x20   print(replies[i] if i < len(replies) else '{\"commands\": []}', flush=True)\n",
    )
    .unwrap();
    let map = root().join("environments/thesis-fig3-1-3x3.env");
    let out = oprc(
        dir.path(),
        &[
            "run",
            map.to_str().unwrap(),
            "--drones",
            "2",
            "--policy",
            "cmd:python3 answer.py",
            "--json",
        ],
    );
    let line: ResultLine = serde_json::from_str(out.stdout.trim()).unwrap();
    assert_eq!((line.completed, line.time, line.rejected), (true, 24, 0));
    let sent = std::fs::read_to_string(dir.path().join("messages.txt")).unwrap();
    assert_eq!(sent, messages);
}

/// The `## \`oprc NAME\`` section of docs/cli.md.
fn cli_section<'a>(doc: &'a str, command: &str) -> &'a str {
    let heading = format!("## `oprc {command}`\n");
    let start = doc
        .find(&heading)
        .unwrap_or_else(|| panic!("docs/cli.md has no section for {command}"));
    let body = &doc[start + heading.len()..];
    &body[..body.find("\n## ").unwrap_or(body.len())]
}

#[test]
fn cli_doc_names_every_flag_of_every_command() {
    let doc = read_doc("docs/cli.md");
    let commands = [
        "run",
        "batch",
        "summarize",
        "verify",
        "export",
        "view",
        "play",
        "generate",
        "bound",
        "policies",
    ];
    let here = root();
    for command in commands {
        let help = oprc(&here, &[command, "--help"]).stdout;
        let section = cli_section(&doc, command);
        for line in help.lines() {
            let line = line.trim_start();
            let flag = line
                .split(", ")
                .last()
                .filter(|_| line.starts_with('-'))
                .and_then(|rest| rest.split([' ', '=']).next())
                .filter(|f| f.starts_with("--") && *f != "--help");
            if let Some(flag) = flag {
                assert!(
                    section.contains(&format!("`{flag}")),
                    "docs/cli.md, oprc {command}: {flag} is not described"
                );
            }
        }
    }
}

/// GitHub's anchor for a heading: lower case, punctuation dropped, spaces as hyphens.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

fn anchors(markdown: &str) -> Vec<String> {
    let mut in_code = false;
    let mut found = Vec::new();
    for line in markdown.lines() {
        if line.starts_with("```") {
            in_code = !in_code;
        } else if !in_code && line.starts_with('#') {
            found.push(anchor(line.trim_start_matches('#')));
        }
    }
    found
}

#[test]
fn relative_links_in_the_docs_lead_to_files_and_headings_that_exist() {
    let mut pages = vec![root().join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    pages.extend(docs);
    for page in pages {
        let text = std::fs::read_to_string(&page).unwrap();
        for target in text
            .split("](")
            .skip(1)
            .filter_map(|rest| rest.split(')').next())
        {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (file, fragment) = target.split_once('#').unwrap_or((target, ""));
            let linked = if file.is_empty() {
                page.clone()
            } else {
                page.parent().unwrap().join(file)
            };
            assert!(
                linked.exists(),
                "{}: the link {target} leads nowhere",
                page.display()
            );
            if !fragment.is_empty() {
                let heads = anchors(&std::fs::read_to_string(&linked).unwrap());
                assert!(
                    heads.iter().any(|h| h == fragment),
                    "{}: the link {target} names no heading of {}",
                    page.display(),
                    linked.display()
                );
            }
        }
    }
}

/// The cells of a Markdown table row, trimmed.
fn cells(row: &str) -> Vec<String> {
    let inner = row.trim().trim_start_matches('|').trim_end_matches('|');
    inner.split(" | ").map(|c| c.trim().to_string()).collect()
}

#[test]
fn readme_policy_figures_are_those_of_results_md() {
    let results = read_doc("docs/results.md");
    let section = &results[results
        .find("## Nominal maps")
        .expect("results.md has a nominal section")..];
    let rows: Vec<&str> = section.lines().filter(|l| l.starts_with('|')).collect();
    let column = cells(rows[0])
        .iter()
        .position(|c| c == "3 drones")
        .expect("a 3-drone column");
    let measured: Vec<(String, String)> = rows
        .iter()
        .skip(2)
        .take_while(|r| r.starts_with("| `"))
        .map(|r| {
            let c = cells(r);
            (c[0].clone(), c[column].clone())
        })
        .collect();

    let readme = read_doc("README.md");
    let begin = readme
        .find("<!-- policies: begin")
        .expect("the README marks its table");
    let end = readme.find("<!-- policies: end -->").expect("and its end");
    let mut checked = 0;
    for row in readme[begin..end].lines().filter(|l| l.starts_with("| `")) {
        let c = cells(row);
        let figure = c.last().unwrap();
        match measured.iter().find(|(policy, _)| *policy == c[0]) {
            Some((_, cell)) => {
                assert_eq!(figure, cell, "README figure of {}", c[0]);
                checked += 1;
            }
            None => assert_eq!(figure, "—", "{} has a figure results.md does not", c[0]),
        }
    }
    assert!(
        checked >= 7,
        "the README's table lists the measured policies"
    );
}

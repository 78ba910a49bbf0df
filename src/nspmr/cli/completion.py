"""``nspmr completion bash``: a bash completion script made from the parser itself.

No completion library is needed: the script is generated from the argparse
parser, so it always knows the commands, their flags, the flags' choices, the
planner names (also after a comma, for ``--planners a,b``), the built-in
scenarios, and which flags take a file or a directory.  zsh runs it too after
``autoload -U bashcompinit && bashcompinit``.
"""

from __future__ import annotations

import argparse
import re
import shlex

from nspmr.planners import PLANNERS

#: flags whose value is a planner name or a comma-separated list of planner configs
PLANNER_FLAGS = ("--planner", "--planners", "-p")
#: flags whose value is a directory
DIR_FLAGS = ("--out", "--html")


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _flags(p: argparse.ArgumentParser) -> tuple[list[str], dict[str, list[str]], list[str],
                                                 set[str]]:
    """(every flag, flag -> choices, the flags that take a value, those that take a file)."""
    flags: list[str] = []
    choices: dict[str, list[str]] = {}
    valued: list[str] = []
    files: set[str] = set()
    for a in p._actions:
        if not a.option_strings:
            continue
        flags += a.option_strings
        if a.nargs != 0:
            valued += a.option_strings
            if a.choices:
                for o in a.option_strings:
                    choices[o] = [str(c) for c in a.choices]
            if re.search(r"FILE|DB|\.[a-z]+", str(a.metavar or "")):
                files.update(a.option_strings)
    return flags, choices, valued, files


def _words(items) -> str:
    return shlex.quote(" ".join(items))


def bash_script(parser: argparse.ArgumentParser) -> str:
    """The bash completion script of ``parser`` (the ``nspmr`` parser)."""
    from nspmr.scenarios.catalogue import BUILTIN

    subs = _subparsers(parser)
    top = _flags(parser)[0]
    cases, values = [], {}
    for name, p in subs.items():
        flags, choices, valued, files = _flags(p)
        positional = [a for a in p._actions if not a.option_strings
                      and not isinstance(a, argparse._SubParsersAction)]
        pos_choices = [str(c) for a in positional if a.choices for c in a.choices]
        cases.append(f"        {name}) opts={_words(flags)}; pos={_words(pos_choices)};;")
        for flag in valued:
            if flag in choices:
                values[flag] = f"COMPREPLY=($(compgen -W {_words(choices[flag])} -- \"$cur\"))"
            elif flag in PLANNER_FLAGS:
                values[flag] = "_nspmr_planners"
            elif flag in DIR_FLAGS:
                values[flag] = "COMPREPLY=($(compgen -d -- \"$cur\"))"
            elif flag in files:
                values.setdefault(flag, "COMPREPLY=($(compgen -f -- \"$cur\"))")
            else:                            # a number, a point, a name: nothing to offer
                values.setdefault(flag, "COMPREPLY=()")
    value_cases = "\n".join(f"        {flag}) {action}; return;;"
                            for flag, action in sorted(values.items()))
    return f"""# bash completion of nspmr (made by 'nspmr completion bash')
_nspmr_planners() {{
    local pre="" last="$cur"
    if [[ "$cur" == *,* ]]; then pre="${{cur%,*}},"; last="${{cur##*,}}"; fi
    COMPREPLY=($(compgen -P "$pre" -W {_words(PLANNERS)} -- "$last"))
    compopt -o nospace 2>/dev/null
}}

_nspmr() {{
    local cur="${{COMP_WORDS[COMP_CWORD]}}" prev="" cmd="" i opts="" pos=""
    (( COMP_CWORD > 0 )) && prev="${{COMP_WORDS[COMP_CWORD-1]}}"
    for (( i = 1; i < COMP_CWORD; i++ )); do
        case "${{COMP_WORDS[i]}}" in -*) ;; *) cmd="${{COMP_WORDS[i]}}"; break;; esac
    done
    if [[ -z "$cmd" ]]; then
        COMPREPLY=($(compgen -W {_words(list(subs) + top)} -- "$cur"))
        return
    fi
    case "$cmd" in
{chr(10).join(cases)}
        *) return;;
    esac
    case "$prev" in
{value_cases}
    esac
    if [[ "$cur" == -* ]]; then
        COMPREPLY=($(compgen -W "$opts" -- "$cur"))
    elif [[ -n "$pos" ]]; then
        COMPREPLY=($(compgen -W "$pos" -- "$cur"))
    else
        COMPREPLY=($(compgen -W {_words(BUILTIN)} -- "$cur") $(compgen -f -- "$cur"))
    fi
}}
complete -o filenames -F _nspmr nspmr
"""

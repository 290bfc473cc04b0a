# bash completion for skein (installed to share/bash-completion/completions/skein)
_skein()
{
    local cur prev cmd
    cur=${COMP_WORDS[COMP_CWORD]}
    prev=${COMP_WORDS[COMP_CWORD-1]}
    cmd=${COMP_WORDS[1]}
    if [ "$COMP_CWORD" -eq 1 ]; then
        COMPREPLY=($(compgen -W "run sample track synth analyze perturb info help --version --help" -- "$cur"))
        return
    fi
    case "$prev" in
        -o|--points|--boundary|--flow-csv) COMPREPLY=($(compgen -f -- "$cur")); return;;
        -t) COMPREPLY=($(compgen -W "0 1 2 4 8" -- "$cur")); return;;
    esac
    case "$cmd" in
        run) COMPREPLY=($(compgen -W "-o -t --resume --quiet --help" -- "$cur"))
             [ "${cur#-}" = "$cur" ] && COMPREPLY+=($(compgen -f -X '!*.ini' -- "$cur") $(compgen -d -- "$cur"));;
        sample) COMPREPLY=($(compgen -W "--points -o --help" -- "$cur") $(compgen -f -- "$cur"));;
        analyze) COMPREPLY=($(compgen -W "-o --grid --width --threshold --fd-points --fit-from --fit-below --fit-offset
                 --fit-defects --plateau-window --plateau-rtol --slab-normal --slab-thickness --slab-depth
                 --slab-window --no-vtp --quiet --flow-csv --help" -- "$cur") $(compgen -d -- "$cur"));;
        perturb) COMPREPLY=($(compgen -W "--aspect -o --help" -- "$cur") $(compgen -d -- "$cur"));;
        track) COMPREPLY=($(compgen -W "detect link flow -o -t --radius --threshold --median --3d --channel
               --pixel-size --z-step --frame-interval --help" -- "$cur") $(compgen -f -- "$cur"));;
        help) COMPREPLY=($(compgen -W "run sample track synth analyze perturb info help config" -- "$cur"));;
        *) COMPREPLY=($(compgen -f -- "$cur"));;
    esac
}
complete -F _skein skein

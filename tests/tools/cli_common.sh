# Shared by the CLI test drivers: `expect CODE NAME -- command...` runs the command, checks its
# exit code (so a signal, 128+, always fails) and that a failure says something on stderr.
# Uses $work (a scratch folder) and counts into $passes / $fails.
passes=0; fails=0
expect() {
  local want=$1 name=$2; shift 3
  "$@" > "$work/out.txt" 2> "$work/err.txt"; local got=$?
  if [ "$got" -ne "$want" ]; then
    echo "FAIL $name: exit $got, expected $want"; sed 's/^/  | /' "$work/err.txt" | head -5; fails=$((fails+1))
  elif [ "$want" -ne 0 ] && [ "$(wc -l < "$work/err.txt")" -lt 1 ]; then
    echo "FAIL $name: no message on stderr"; fails=$((fails+1))
  else
    passes=$((passes+1))
  fi
}

# Sourced by make_ca.sh and make_identity.sh, in the directory they write:
# refuses one that another user owns or that group or others may write.
# There anyone could plant or swap the request, extension or document files
# between two openssl steps (and have the CA sign their own key); in a
# directory only this user can change, nobody can.
require_private_dir() {
  local script="$1" dir="$2" owner mode
  owner="$(stat -c %u .)"
  mode="$(stat -c %a .)"
  if [ "$owner" != "$(id -u)" ]; then
    echo "$script: $dir: owned by uid $owner, not by this user: keys are made only in a directory of one's own" >&2
    exit 2
  fi
  if [ $((8#$mode & 8#022)) -ne 0 ]; then
    echo "$script: $dir: writable by group or others (mode $mode): anyone could swap the files a key is made from; use a new directory" >&2
    exit 2
  fi
}

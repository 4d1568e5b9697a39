#!/usr/bin/env bash
# A throwaway PostgreSQL server on loopback for the tests and benchmarks.
#   scripts/postgres.sh start   installs PostgreSQL if needed, starts it, prints its URL
#   scripts/postgres.sh stop
#   scripts/postgres.sh url
set -euo pipefail
PORT="${REMOTEHRI_PGPORT:-54329}"
DATA="${REMOTEHRI_PGDATA:-/tmp/remotehri-pg-$PORT}"
URL="postgresql://postgres@127.0.0.1:$PORT/postgres"

bindir() {
  local found
  found=$(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -n 1 || true)
  echo "$found"
}

as_pg() {
  if [ "$(id -u)" = 0 ]; then runuser -u postgres -- "$@"; else "$@"; fi
}

install_postgres() {
  if [ -z "$(bindir)" ]; then
    echo "postgres.sh: installing Debian's postgresql" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null
    apt-get install -y -qq postgresql >/dev/null
  fi
  if [ "$(id -u)" = 0 ] && ! id postgres >/dev/null 2>&1; then
    useradd --system --home /var/lib/postgresql --shell /bin/bash postgres
  fi
}

case "${1:-}" in
  start)
    install_postgres
    BIN=$(bindir)
    if as_pg "$BIN/pg_ctl" -D "$DATA" status >/dev/null 2>&1; then echo "$URL"; exit 0; fi
    if [ ! -f "$DATA/PG_VERSION" ]; then
      mkdir -p "$DATA"
      [ "$(id -u)" = 0 ] && chown postgres "$DATA"
      as_pg "$BIN/initdb" -D "$DATA" -U postgres --auth=trust -E UTF8 >/dev/null
    fi
    # Durability settings stay at their defaults: the crash tests rely on them.
    as_pg "$BIN/pg_ctl" -D "$DATA" -l "$DATA/server.log" -w -t 60 \
      -o "-c listen_addresses=127.0.0.1 -p $PORT -c max_connections=300 -k /tmp" start >/dev/null
    echo "$URL"
    ;;
  stop)
    BIN=$(bindir)
    [ -n "$BIN" ] && as_pg "$BIN/pg_ctl" -D "$DATA" -m fast -w stop >/dev/null 2>&1 || true
    ;;
  url) echo "$URL" ;;
  *) echo "usage: $0 start|stop|url" >&2; exit 2 ;;
esac

"""``flyingbelt app``: the installer's app in the browser (Voilà on 127.0.0.1)."""

from __future__ import annotations


def cmd_app(args) -> int:
    import signal

    from flyingbelt.app import server

    def terminate(*_):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, terminate)  # a kill stops Voilà (and its kernels) too
    proc, url = server.start(args.port, args.settings)
    print(f"the installer app: {url}  (Ctrl-C stops it)", flush=True)
    try:
        return proc.wait()
    except KeyboardInterrupt:
        return 0
    finally:
        server.stop(proc)


def register(sub) -> None:
    p = sub.add_parser("app", help="the installer's app in the browser (Voilà on 127.0.0.1)")
    p.add_argument("--port", type=int, help="the port (default: a free one)")
    p.add_argument("--settings", metavar="DIR",
                   help="the settings folder (default: $FLYINGBELT_APP_DIR, else "
                        "~/.config/flyingbelt)")
    p.set_defaults(func=cmd_app)

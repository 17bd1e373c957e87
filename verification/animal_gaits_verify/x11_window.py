"""Where this process's window is on an X screen: what `gaits-cosim --viewer --screenshot` crops
the screen capture to.

MuJoCo's passive viewer opens its GLFW window in its own thread and does not expose it, and sizes
it at 2/3 of the screen in each dimension (simulate's GlfwAdapter), so a capture of the whole
screen is the view plus whatever lies around it (under Xvfb: black). GLFW sets `_NET_WM_PID` on
every window it creates; this module walks the X window tree (libX11 through ctypes, the library
GLFW itself loads) for a viewable window with this process's id and returns its rectangle in
screen coordinates, clipped to the screen:

    window_rect(":99")          # (x, y, width, height), or None when no such window is mapped
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os

_IS_VIEWABLE = 2      # XWindowAttributes.map_state
_INPUT_OUTPUT = 1     # XWindowAttributes.class
_XA_CARDINAL = 6
_SUCCESS = 0


class _XWindowAttributes(ctypes.Structure):
    _fields_ = [("x", ctypes.c_int), ("y", ctypes.c_int), ("width", ctypes.c_int), ("height", ctypes.c_int),
                ("border_width", ctypes.c_int), ("depth", ctypes.c_int), ("visual", ctypes.c_void_p),
                ("root", ctypes.c_ulong), ("class_", ctypes.c_int), ("bit_gravity", ctypes.c_int),
                ("win_gravity", ctypes.c_int), ("backing_store", ctypes.c_int),
                ("backing_planes", ctypes.c_ulong), ("backing_pixel", ctypes.c_ulong),
                ("save_under", ctypes.c_int), ("colormap", ctypes.c_ulong), ("map_installed", ctypes.c_int),
                ("map_state", ctypes.c_int), ("all_event_masks", ctypes.c_long),
                ("your_event_mask", ctypes.c_long), ("do_not_propagate_mask", ctypes.c_long),
                ("override_redirect", ctypes.c_int), ("screen", ctypes.c_void_p)]


_ERROR_HANDLER = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p)
# A window may be destroyed between listing and querying it: Xlib's default handler would end the
# process on that BadWindow error; this one ignores it (the query's status says it failed).
_ignore_errors = _ERROR_HANDLER(lambda display, event: 0)


def _xlib():
    name = ctypes.util.find_library("X11") or "libX11.so.6"
    x = ctypes.CDLL(name)
    ul, vp, i, ui = ctypes.c_ulong, ctypes.c_void_p, ctypes.c_int, ctypes.c_uint
    x.XOpenDisplay.restype, x.XOpenDisplay.argtypes = vp, [ctypes.c_char_p]
    x.XCloseDisplay.argtypes = [vp]
    x.XDefaultRootWindow.restype, x.XDefaultRootWindow.argtypes = ul, [vp]
    x.XInternAtom.restype, x.XInternAtom.argtypes = ul, [vp, ctypes.c_char_p, i]
    x.XQueryTree.argtypes = [vp, ul, ctypes.POINTER(ul), ctypes.POINTER(ul), ctypes.POINTER(ctypes.POINTER(ul)),
                             ctypes.POINTER(ui)]
    x.XGetWindowAttributes.argtypes = [vp, ul, ctypes.POINTER(_XWindowAttributes)]
    x.XGetWindowProperty.argtypes = [vp, ul, ul, ctypes.c_long, ctypes.c_long, i, ul, ctypes.POINTER(ul),
                                     ctypes.POINTER(i), ctypes.POINTER(ul), ctypes.POINTER(ul),
                                     ctypes.POINTER(ctypes.POINTER(ctypes.c_ubyte))]
    x.XTranslateCoordinates.argtypes = [vp, ul, ul, i, i, ctypes.POINTER(i), ctypes.POINTER(i), ctypes.POINTER(ul)]
    x.XFree.argtypes = [vp]
    x.XSync.argtypes = [vp, i]
    x.XSetErrorHandler.restype, x.XSetErrorHandler.argtypes = vp, [vp]
    return x


def _pid(x, display, window: int, atom: int) -> int | None:
    kind, fmt, n, after = ctypes.c_ulong(), ctypes.c_int(), ctypes.c_ulong(), ctypes.c_ulong()
    data = ctypes.POINTER(ctypes.c_ubyte)()
    if x.XGetWindowProperty(display, window, atom, 0, 1, 0, _XA_CARDINAL, ctypes.byref(kind), ctypes.byref(fmt),
                            ctypes.byref(n), ctypes.byref(after), ctypes.byref(data)) != _SUCCESS:
        return None
    try:
        # Format-32 properties come back as C longs.
        return ctypes.cast(data, ctypes.POINTER(ctypes.c_long))[0] if data and fmt.value == 32 and n.value else None
    finally:
        if data:
            x.XFree(data)


def _children(x, display, window: int) -> list[int]:
    root, parent = ctypes.c_ulong(), ctypes.c_ulong()
    children, n = ctypes.POINTER(ctypes.c_ulong)(), ctypes.c_uint()
    if not x.XQueryTree(display, window, ctypes.byref(root), ctypes.byref(parent), ctypes.byref(children),
                        ctypes.byref(n)):
        return []
    try:
        return [children[k] for k in range(n.value)]
    finally:
        if children:
            x.XFree(children)


def window_rect(display_name: str, pid: int | None = None) -> tuple[int, int, int, int] | None:
    """The largest viewable window of process `pid` (default: this one) on `display_name`, as
    (x, y, width, height) of its contents in screen pixels, clipped to the screen; None when the
    display cannot be opened or has no such window."""
    pid = os.getpid() if pid is None else pid
    x = _xlib()
    display = x.XOpenDisplay(display_name.encode())
    if not display:
        return None
    previous = x.XSetErrorHandler(ctypes.cast(_ignore_errors, ctypes.c_void_p))
    try:
        root = x.XDefaultRootWindow(display)
        screen = _XWindowAttributes()
        if not x.XGetWindowAttributes(display, root, ctypes.byref(screen)):
            return None
        atom = x.XInternAtom(display, b"_NET_WM_PID", 1)
        if not atom:    # no client has set the property: no GLFW window on this display
            return None
        best = None
        stack = _children(x, display, root)
        while stack:
            window = stack.pop()
            stack.extend(_children(x, display, window))  # under a window manager: inside its frames
            attributes = _XWindowAttributes()
            if (not x.XGetWindowAttributes(display, window, ctypes.byref(attributes))
                    or attributes.map_state != _IS_VIEWABLE or attributes.class_ != _INPUT_OUTPUT
                    or _pid(x, display, window, atom) != pid):
                continue
            left, top, child = ctypes.c_int(), ctypes.c_int(), ctypes.c_ulong()
            if not x.XTranslateCoordinates(display, window, root, 0, 0, ctypes.byref(left), ctypes.byref(top),
                                           ctypes.byref(child)):
                continue
            x0, y0 = max(left.value, 0), max(top.value, 0)
            x1 = min(left.value + attributes.width, screen.width)
            y1 = min(top.value + attributes.height, screen.height)
            if x1 > x0 and y1 > y0 and (best is None or (x1 - x0) * (y1 - y0) > best[2] * best[3]):
                best = (x0, y0, x1 - x0, y1 - y0)
        return best
    finally:
        x.XSync(display, 0)   # errors of the requests above reach the ignoring handler, not the previous one
        x.XSetErrorHandler(previous)
        x.XCloseDisplay(display)

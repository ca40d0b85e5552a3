/* hea app: the browser-side size check of uploads (the server checks again). The files never leave the
   browser when they are over the limit; otherwise they are handed to the page's store in one object. */
window.dash_clientside = Object.assign({}, window.dash_clientside, {
    heaApp: {
        checkUpload: function (contents, names, limit) {
            var nu = window.dash_clientside.no_update;
            if (!contents) {
                return [nu, nu, nu];
            }
            var c = Array.isArray(contents) ? contents : [contents];
            var n = Array.isArray(names) ? names : [names];
            var total = 0, big = 0, bigName = "";
            for (var i = 0; i < c.length; i++) {
                var b64 = c[i].slice(c[i].indexOf(",") + 1);
                var pad = b64.endsWith("==") ? 2 : (b64.endsWith("=") ? 1 : 0);
                var s = Math.floor(b64.length * 3 / 4) - pad;
                total += s;
                if (s > big) { big = s; bigName = n[i]; }
            }
            if (total > limit) {
                return [nu, "error: upload of " + (total / 1e6).toFixed(1) + " MB is over the " + (limit / 1e6) +
                    " MB limit (largest: " + bigName + ", " + (big / 1e6).toFixed(1) +
                    " MB; hea app --max-upload-mb raises it)", null];
            }
            return [{contents: c, names: n, at: Date.now()}, "", null];
        },
        /* True once `selector` is in the page and a frame with it has been painted (ui.after_paint): the
           page's heavy parts are requested only then. A page in a background tab gets no frames: after
           `wait` ms it goes on without them. */
        afterPaint: function (selector) {
            var wait = 3000, t0 = Date.now();
            return new Promise(function (resolve) {
                var done = false;
                var finish = function () { if (!done) { done = true; resolve(true); } };
                (function look() {
                    if (document.querySelector(selector) || Date.now() - t0 > wait) {
                        requestAnimationFrame(function () { setTimeout(finish, 0); });
                        setTimeout(finish, 500);
                    } else {
                        setTimeout(look, 25);
                    }
                })();
            });
        }
    }
});

/* Number format of the tables (AG Grid value formatters): `digits` significant digits, trailing zeros
   dropped, integers as they are. */
var dagfuncs = (window.dashAgGridFunctions = window.dashAgGridFunctions || {});
dagfuncs.heaSig = function (v, digits) {
    if (v === null || v === undefined || v === "") { return ""; }
    if (typeof v !== "number") { return String(v); }
    if (Number.isInteger(v) && Math.abs(v) < 1e9) { return String(v); }
    var a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e6)) {
        return v.toExponential(digits - 1).replace(/\.?0+e/, "e");
    }
    return String(parseFloat(v.toPrecision(digits)));
};

/* Enter applies the number typed in a slider's box (Dash's slider takes it on blur only). */
document.addEventListener("keydown", function (e) {
    var t = e.target;
    if (e.key === "Enter" && t && t.tagName === "INPUT" && t.closest && t.closest(".dash-slider-container, .dash-slider, [class*='slider']")) {
        t.blur();
    }
}, true);

'use strict';
// plotly.js for hea app: its core (with scatter) and the trace types the app's pages draw, nothing else
// (hea/app/plotlyjs.py lists them; a test checks the pages use no other). The full bundle's top-level code
// took about 1 s of the browser's main thread on a cold load (perf/RESULTS.md); the 3-D traces, whose WebGL
// modules are most of what is left, are evaluated when the first figure with one is drawn.
var Plotly = require('plotly.js/lib/core');

Plotly.register([require('plotly.js/lib/bar'), require('plotly.js/lib/histogram'), require('plotly.js/lib/image')]);

// esbuild keeps each CommonJS module in a closure run on its first require: these run on first use
var LATER = {
    mesh3d: function () { return require('plotly.js/lib/mesh3d'); },
    scatter3d: function () { return require('plotly.js/lib/scatter3d'); }
};

function registerUsed(traces) {
    if (!Array.isArray(traces)) { return; }
    for (var i = 0; i < traces.length; i++) {
        var type = traces[i] && traces[i].type;
        if (type && LATER[type]) {
            var mod = LATER[type]();
            delete LATER[type];
            Plotly.register(mod);
        }
    }
}

// every way a trace gets into a plot: newPlot/react take (gd, data, ...) or (gd, {data, layout, ...})
['newPlot', 'react'].forEach(function (name) {
    var call = Plotly[name];
    Plotly[name] = function (gd, data) {
        registerUsed(data && !Array.isArray(data) ? data.data : data);
        return call.apply(this, arguments);
    };
});
var addTraces = Plotly.addTraces;
Plotly.addTraces = function (gd, traces) {
    registerUsed(Array.isArray(traces) ? traces : [traces]);
    return addTraces.apply(this, arguments);
};

module.exports = Plotly;

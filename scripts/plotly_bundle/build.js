// esbuild with plotly.js's own settings (its esbuild-config.js), minified, license comments kept at the end
const esbuild = require('esbuild');
const { environmentPlugin } = require('esbuild-plugin-environment');
const { glsl } = require('esbuild-plugin-glsl');
const InlineCSSPlugin = require('esbuild-plugin-inline-css');
const version = require('plotly.js/package.json').version;

const [outfile, traces] = process.argv.slice(2);
esbuild
    .build({
        entryPoints: [__dirname + '/entry.js'],
        outfile,
        format: 'iife',
        globalName: 'Plotly',
        bundle: true,
        minify: true,
        sourcemap: false,
        legalComments: 'eof',
        banner: {
            js:
                '/**\n* plotly.js (hea-toolkit partial bundle: ' + traces + ') v' + version + '\n' +
                '* Copyright 2012-2026, Plotly, Inc.\n* All rights reserved.\n* Licensed under the MIT license\n' +
                '* Built by scripts/build_plotly_bundle.sh from the npm package plotly.js@' + version + '\n*/'
        },
        plugins: [InlineCSSPlugin(), glsl({ minify: true }), environmentPlugin({ NODE_DEBUG: false })],
        alias: { regl: '@plotly/regl', stream: 'stream-browserify' },
        define: { global: 'window', 'define.amd': 'false' },
        target: 'es2016',
        logLevel: 'info'
    })
    .catch(() => process.exit(1));

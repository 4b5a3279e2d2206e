// SPDX-License-Identifier: LGPL-2.1-or-later
// The browser a test drives: BALANCE_BROWSER=chromium (the default: Debian's
// /usr/bin/chromium over the DevTools protocol) or firefox (Debian's
// /usr/bin/firefox-esr over WebDriver BiDi), both through puppeteer-core;
// BALANCE_CHROMIUM or BALANCE_FIREFOX name another executable.  A test whose
// browser or puppeteer-core is missing exits 77 (skipped): tools/deps.sh
// installs them.
import { existsSync } from 'node:fs';

const kBrowsers = {
  chromium: { env: 'BALANCE_CHROMIUM', path: '/usr/bin/chromium', apt: 'chromium' },
  firefox: { env: 'BALANCE_FIREFOX', path: '/usr/bin/firefox-esr', apt: 'firefox-esr' },
};

// { name, executable, puppeteer } for the browser under test; exits 77
// when it cannot run.
export async function browserUnderTest() {
  const name = process.env.BALANCE_BROWSER || 'chromium';
  const b = kBrowsers[name];
  if (!b) {
    console.error(`BALANCE_BROWSER=${name}: not one of ${Object.keys(kBrowsers).join(', ')}`);
    process.exit(2);
  }
  const executable = process.env[b.env] || b.path;
  if (!existsSync(executable)) {
    console.log(`${executable} missing (tools/deps.sh installs ${b.apt}): skipped`);
    process.exit(77);
  }
  let puppeteer;
  try {
    puppeteer = (await import('puppeteer-core')).default;
  } catch {
    console.log('puppeteer-core missing (tools/deps.sh runs npm install in tests/web): skipped');
    process.exit(77);
  }
  return { name, executable, puppeteer };
}

// Starts it headless with a profile of its own in `profile` (a fresh directory).
export function launchBrowser({ name, executable, puppeteer }, profile) {
  if (name === 'firefox') {
    return puppeteer.launch({
      browser: 'firefox',
      executablePath: executable,
      headless: true,
      userDataDir: profile,
      extraPrefsFirefox: {
        // A URL with a login (http://USER:PASSWORD@HOST/...) opens without the
        // "you are about to log in" confirmation, as a script expects.
        'network.http.phishy-userpass-length': 255,
      },
    });
  }
  return puppeteer.launch({
    executablePath: executable,
    headless: true,
    userDataDir: profile,
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--no-first-run',
           '--disable-component-update', '--disable-sync'],
  });
}

/* Line numbers beside the source editor (textarea.source-editor): a gutter that follows the text and
   its scrolling. The caret jump to a parse error's line is kb.js's; this only numbers the lines so the
   error's "line N" can be found by eye. Without this file the editor works as before. */
(function () {
  "use strict";

  function number(textarea) {
    var style = window.getComputedStyle(textarea);
    var wrapper = document.createElement("div");
    wrapper.className = "line-numbered";
    wrapper.style.display = "flex";
    wrapper.style.alignItems = "stretch";
    var gutter = document.createElement("pre");
    gutter.className = "line-numbers";
    gutter.setAttribute("aria-hidden", "true");
    ["fontFamily", "fontSize", "lineHeight", "paddingTop", "paddingBottom", "borderTopWidth", "borderBottomWidth"]
      .forEach(function (property) { gutter.style[property] = style[property]; });
    gutter.style.margin = "0";
    gutter.style.borderStyle = "solid";
    gutter.style.borderColor = "transparent";
    gutter.style.paddingLeft = "0.4em";
    gutter.style.paddingRight = "0.5em";
    gutter.style.textAlign = "right";
    gutter.style.overflow = "hidden";
    gutter.style.userSelect = "none";
    gutter.style.opacity = "0.6";
    gutter.style.minWidth = "3ch";
    // moving the textarea into the wrapper drops its focus: keep the caret kb.js may have put on an error
    var focused = document.activeElement === textarea;
    var start = textarea.selectionStart, end = textarea.selectionEnd, top = textarea.scrollTop;
    textarea.parentNode.insertBefore(wrapper, textarea);
    wrapper.appendChild(gutter);
    wrapper.appendChild(textarea);
    textarea.style.flex = "1";
    if (focused) {
      textarea.focus();
      textarea.setSelectionRange(start, end);
    }
    textarea.scrollTop = top;

    var shown = 0;
    function refresh() {
      var count = textarea.value.split("\n").length;
      if (count !== shown) {
        var lines = [];
        for (var i = 1; i <= count; i++) lines.push(i);
        gutter.textContent = lines.join("\n") + "\n";
        shown = count;
      }
      gutter.style.height = textarea.clientHeight + "px";
      gutter.scrollTop = textarea.scrollTop;
    }
    textarea.addEventListener("input", refresh);
    textarea.addEventListener("scroll", function () { gutter.scrollTop = textarea.scrollTop; });
    window.addEventListener("resize", refresh);
    refresh();
  }

  document.addEventListener("DOMContentLoaded", function () {
    document.querySelectorAll("textarea.source-editor").forEach(number);
  });
})();
